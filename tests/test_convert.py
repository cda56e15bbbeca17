"""`graphrt convert`: the lecture's text form of a state machine to a YAML document."""
from __future__ import annotations

from pathlib import Path

import pytest

from graphrt.cli.main import main
from graphrt.compile.validate import validate_file
from graphrt.diagnostics import GraphError
from graphrt.document.reader import read_document
from graphrt.document.textform import parse_text_machine, schema_reference, to_document

COMPLEX_JUMP = """\
stand {JUMP_PRESS stand2crouch}
stand2crouch {JUMP_RELEASE hop END crouch}
crouch {JUMP_RELEASE takeoff}
takeoff {END float}
hop {END float}
float {NEAR_GROUND land}
land {END stand}
"""
STATES = ["stand", "stand2crouch", "crouch", "takeoff", "hop", "float", "land"]

SKEL = """balljoint root {
  offset 0 1 0
  balljoint knee {
    offset 0 -0.5 0
    rotxlimit -2 0
  }
}
"""


def write_anim(path: Path, end: float, bend: float) -> None:
    """A tiny 9-channel clip for the 2-joint rig: root tx ty tz, root rx ry rz, knee rx ry rz."""
    channels = []
    for c in range(9):
        rest = 1.0 if c == 1 else 0.0
        mid = rest + (bend if c == 6 else 0.0)
        channels.append(f"  channel {{\n    extrapolate constant constant\n    keys 2 {{\n"
                        f"      0 {rest} flat flat\n      {end} {mid} flat flat\n    }}\n  }}\n")
    path.write_text(f"animation {{\n  range 0 {end}\n  numchannels 9\n" + "".join(channels) + "}\n")


@pytest.fixture
def jump_assets(tmp_path: Path) -> tuple[Path, Path, Path]:
    (tmp_path / "jump.txt").write_text(COMPLEX_JUMP)
    (tmp_path / "rig").mkdir()
    (tmp_path / "rig" / "legs.skel").write_text(SKEL)
    clips = tmp_path / "clips"
    clips.mkdir()
    for i, state in enumerate(STATES):
        write_anim(clips / f"{state}.anim", 0.5 + 0.1 * i, -0.2 * i)
    return tmp_path / "jump.txt", tmp_path / "rig" / "legs.skel", clips


def test_the_complex_jump_converts_to_a_document_that_validates(capsys, jump_assets, tmp_path: Path):
    text, rig, clips = jump_assets
    out = tmp_path / "out" / "jump.yaml"
    code = main(["convert", str(text), "--rig", str(rig), "--clips", str(clips), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    written = out.read_text()
    assert written.startswith("# yaml-language-server: $schema=")
    result = validate_file(out, [tmp_path])
    # valid, but 'float' waits for NEAR_GROUND, which only a mover sends (review R6 A3):
    # the warning is printed by convert and the file's header says what to add
    assert result.valid and [(d.code, d.line) for d in result.diagnostics] == [("needs-mover", 38)], \
        [d.format() for d in result.diagnostics]
    assert f"{out}:38:27: warning[needs-mover]: the transition waits for NEAR_GROUND" in err
    assert "# 'float' waits for NEAR_GROUND, which the mover sends: add a `mover:` block" in written
    doc = result.document
    machine = doc.machines["jump"]
    assert machine.initial == "stand" and list(machine.states) == STATES
    assert doc.rig == "../rig/legs.skel" and doc.clips["hop"].source == "../clips/hop.anim"
    assert doc.events == ["JUMP_PRESS", "JUMP_RELEASE"]
    assert doc.nodes["main"].machine == "jump" and doc.output == "main"
    ends = {name: state.end for name, state in machine.states.items()}
    assert ends == {"stand": "loop", "stand2crouch": "event", "crouch": "loop", "takeoff": "event",
                    "hop": "event", "float": "loop", "land": "event"}
    assert [(t.from_, t.on, t.to) for t in machine.transitions] == [
        ("stand", "JUMP_PRESS", "stand2crouch"), ("stand2crouch", "JUMP_RELEASE", "hop"),
        ("stand2crouch", "END", "crouch"), ("crouch", "JUMP_RELEASE", "takeoff"), ("takeoff", "END", "float"),
        ("hop", "END", "float"), ("float", "NEAR_GROUND", "land"), ("land", "END", "stand")]
    assert len(result.clips) == 7 and result.rig.num_floats == 9


def test_without_rig_and_clips_the_document_has_placeholders(capsys, jump_assets, tmp_path: Path):
    text, _rig, _clips = jump_assets
    assert main(["convert", str(text)]) == 0
    written, err = capsys.readouterr()
    read = read_document(written, filename=str(tmp_path / "jump.yaml"))
    assert read.ok, [d.format() for d in read.diagnostics]
    assert read.document.rig == "rig.skel" and read.document.clips["float"].source == "clips/float.anim"
    assert "graphrt convert jump.txt --rig RIG --clips DIR" in written
    assert "# 'float' waits for NEAR_GROUND, which the mover sends" in written
    # a template is not checked against its placeholder files, but its warnings show
    assert "<stdout>:40:27: warning[needs-mover]" in err and "file-missing" not in err


def test_missing_clips_are_all_named(capsys, jump_assets, tmp_path: Path):
    text, rig, clips = jump_assets
    (clips / "hop.anim").unlink()
    (clips / "float.anim").rename(clips / "flaot.anim")
    code = main(["convert", str(text), "--rig", str(rig), "--clips", str(clips), "-o", str(tmp_path / "x.yaml")])
    err = capsys.readouterr().err
    assert code == 1 and not (tmp_path / "x.yaml").exists()
    assert "state 'hop' needs a clip file 'hop.anim'" in err and "did you mean 'flaot.anim'?" in err
    assert f"{text}:5:1: error[convert-missing-clip]" in err


@pytest.mark.parametrize("source, expected", [
    ("stand { JUMP_PRESS crouch\ncrouch { END stand }\n", [("textform-syntax", 2, 1)]),
    ("stand { JUMP_PRESS }\n", [("textform-syntax", 1, 9)]),
    ("stand JUMP_PRESS crouch\n", [("textform-syntax", 1, 7)]),
    ("stand { JUMP crouhc }\ncrouch {}\n", [("textform-unknown-state", 1, 14)]),
    ("a { X a }\n// a comment\na { }\n", [("textform-duplicate-state", 3, 1)]),
    ("stand { JUMP_PRESS crouch }}\ncrouch {}\n", [("textform-syntax", 1, 28)]),
    ("# nothing but a comment\n", [("textform-syntax", 1, 1)]),
    ("stand { END stand }\n1bad { }\n", [("textform-syntax", 2, 1)]),
])
def test_syntax_errors_have_line_and_column(source: str, expected):
    with pytest.raises(GraphError) as info:
        parse_text_machine(source, file="m.txt")
    assert [(d.code, d.line, d.column) for d in info.value.errors] == expected


def test_states_without_transitions_are_final_and_names_are_quoted_when_needed():
    machine = parse_text_machine("idle { on yes }\nyes {}\n", name="m")
    doc = to_document(machine)
    assert doc["machines"]["m"]["states"]["yes"] == {"clip": "yes", "final": True}
    assert doc["events"] == ["on"]
    from graphrt.document.textform import dump_yaml
    text = dump_yaml(doc)
    assert '{from: idle, on: "on", to: "yes"}' in text
    read = read_document(text, filename="m.yaml")
    assert read.ok and read.document.machines["m"].transitions[0].on == "on"


def test_the_modeline_points_at_the_repository_schema(tmp_path: Path):
    repo = tmp_path / "repo"
    (repo / "schemas").mkdir(parents=True)
    (repo / "schemas" / "graph.schema.json").write_text("{}")
    (repo / "graphs" / "deep").mkdir(parents=True)
    assert schema_reference(repo / "graphs" / "deep" / "x.yaml") == "../../schemas/graph.schema.json"
    assert schema_reference(repo / "x.yaml") == "schemas/graph.schema.json"
    outside = schema_reference(tmp_path / "elsewhere" / "x.yaml")
    assert outside.endswith("schemas/graph.schema.json")


def test_usage_and_input_errors(capsys, tmp_path: Path):
    assert main(["convert", str(tmp_path / "missing.txt")]) == 2
    (tmp_path / "m.txt").write_text("a { X }\n")
    assert main(["convert", str(tmp_path / "m.txt")]) == 1
    assert f"{tmp_path / 'm.txt'}:1:5: error[textform-syntax]" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "m.txt"), "--rig", str(tmp_path / "none.skel")]) == 2


def test_a_modeline_to_a_missing_schema_says_how_to_write_it(capsys, jump_assets, tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch):
    """Review R6 B1: an installed graphrt (no schema file beside it) and no repository
    schema above the output: the modeline names schemas/graph.schema.json beside the
    output, and convert says which `graphrt schema -o` makes that file."""
    text, _rig, _clips = jump_assets
    monkeypatch.chdir(tmp_path)
    from graphrt.document import textform
    monkeypatch.setattr(textform, "schema_reference", lambda output: "schemas/graph.schema.json")
    out = tmp_path / "made" / "jump.yaml"
    assert main(["convert", str(text), "-o", str(out)]) == 0
    assert out.read_text().startswith("# yaml-language-server: $schema=schemas/graph.schema.json\n")
    err = capsys.readouterr().err
    assert "`graphrt schema -o made/schemas/graph.schema.json` writes it" in err
    assert main(["schema", "-o", "made/schemas/graph.schema.json"]) == 0      # makes the folder too
    assert (tmp_path / "made" / "schemas" / "graph.schema.json").is_file()
    capsys.readouterr()
    assert main(["convert", str(text), "-o", str(out)]) == 0
    assert "graphrt schema" not in capsys.readouterr().err
