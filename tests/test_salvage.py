"""Schema errors do not hide the other checks (`graphrt.document.salvage`): unknown keys
are ignored, entries with a schema error are dropped, references to dropped entries are
not reported again. The mixed corpus files (tests/invalid/schema_*.yaml) list the exact
codes and lines; here: the rule over the whole corpus, the API, and the salvage itself."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.cli.main import main
from graphrt.compile.codes import SEMANTIC_CODES, all_codes
from graphrt.compile.validate import validate_text
from graphrt.diagnostics import GraphError
from graphrt.document.reader import read_document

from test_validate import ASSETS, corpus_files, expectations

# Corpus files whose problems are all semantic (found after the schema check) and whose
# text is a block mapping, so a line appended at the end is one more top-level key.
SEMANTIC = [p for p in corpus_files()
            if p.suffix == ".yaml" and p.exists() and "# limits:" not in p.read_text("utf-8", "replace")
            and all(code in SEMANTIC_CODES for code, _l, _c in expectations(p)[0])]


def codes_at(result) -> list[tuple[str, int, int]]:
    return sorted((d.code, d.line, d.column) for d in result.diagnostics)


def test_the_semantic_corpus_is_large_enough_to_mean_something():
    assert len(SEMANTIC) >= 30


@pytest.mark.parametrize("path", SEMANTIC, ids=lambda p: p.name)
def test_an_unknown_top_level_key_hides_nothing(path: Path):
    text = path.read_text("utf-8")
    lines = text.count("\n") + (0 if text.endswith("\n") else 1)
    result = validate_text(text.rstrip("\n") + "\ncolour: blue\n", file=str(path), roots=[ASSETS])
    expected, _limits = expectations(path)
    assert codes_at(result) == sorted(expected + [("unknown-key", lines + 1, 1)]), \
        "\n".join(d.format() for d in result.diagnostics)
    assert not result.valid and result.document is None and result.dag is None


def test_the_api_lists_every_problem_at_once():
    text = ("graphrt: 1\nclips:\n  walk: {source: walk.anim}\nnodes:\n"
            "  p: {type: clip, clip: wlk, rate: \"speed +\"}\noutput: p\nb: 1\n")
    result = validate_text(text, file="g3.yaml", load_assets=False)
    with pytest.raises(GraphError) as info:
        result.raise_for_errors()
    got = [(d.code, d.line) for d in info.value.errors]
    assert got == [("no-rig", 1), ("file-missing", 3), ("unknown-clip", 5), ("expr-syntax", 5), ("unknown-key", 7)]


def test_the_cli_prints_every_problem_of_a_mixed_document(capsys):
    path = Path(__file__).parent / "invalid" / "schema_bad_transition.yaml"
    assert main(["validate", str(path), "--root", str(ASSETS)]) == 1
    out = capsys.readouterr().out
    for code, line, col in expectations(path)[0]:
        assert f"{path}:{line}:{col}: error[{code}]: " in out, out
    assert "unreachable-state" not in out and "unknown-name" not in out and "unknown-parameter" not in out


def test_a_bad_rig_is_not_also_a_missing_rig_and_anim_clips_wait_for_it():
    text = ("graphrt: 1\nrig: {source: tiny.skel, scale: \"2\"}\nclips:\n  stand: {source: stand.anim}\n"
            "nodes:\n  p: {type: clip, clip: stnd}\noutput: p\n")
    result = validate_text(text, file=str(ASSETS / "doc.yaml"))
    assert [(d.code, d.line) for d in result.diagnostics] == [("wrong-type", 2), ("unknown-clip", 6)]


def test_without_nodes_or_output_there_is_nothing_to_check():
    text = "graphrt: 1\nclips:\n  walk: {source: nowhere.anim}\nnodes:\n  p: {type: clip, clip: wlk}\n"
    result = validate_text(text, file="no_output.yaml")
    assert [d.code for d in result.diagnostics] == ["missing-key"]
    assert read_document(text, filename="no_output.yaml").salvage is None


def test_salvage_keeps_the_file_positions_and_leaves_shared_values_alone():
    text = ("graphrt: 1\nclips:\n  walk: {source: walk.anim}\nnodes:\n"
            "  p: &player {type: clip, clip: walk, rat: 1}\n  q: *player\n  r: {type: mirror, input: p, f: 2}\n"
            "output: r\nmachines:\n  m:\n    initial: a\n    states: {a: {}, b: {}}\n    transitions:\n"
            "      - {from: a, to: b, fade: x}\n      - {from: a, to: c, fade: y}\n      - {from: b, to: a, on: E}\n")
    read = read_document(text, filename="s.yaml")
    s = read.salvage
    assert s is not None and read.document is None
    assert set(s.ignored) == {("nodes", "p", "rat"), ("nodes", "q", "rat"), ("nodes", "r", "f")}
    assert s.dropped == (("machines", "m", "transitions", 0), ("machines", "m", "transitions", 1))
    assert s.kept == {("machines", "m", "transitions"): (2,)}
    assert s.original_path(("machines", "m", "transitions", 0, "on")) == ("machines", "m", "transitions", 2, "on")
    # the aliased node lost its unknown key once, in a copy: the parsed data is as read
    assert read.data["nodes"]["p"]["rat"] == 1 and read.data["nodes"]["q"] is read.data["nodes"]["p"]
    assert set(s.document.nodes) == {"p", "q", "r"}
    assert s.covers(("machines", "m", "transitions", 1, "to")) and not s.covers(("machines", "m", "states"))
    assert s.touched(("machines", "m")) and not s.touched(("nodes",))


BASE = {
    "graphrt": 1,
    "parameters": {"speed": {"type": "float", "default": 0.5}},
    "events": ["GO"],
    "clips": {"walk": {"source": "walk.anim", "markers": {"step": [0.1]}}},
    "nodes": {"p": {"type": "clip", "clip": "walk", "rate": "speed"},
              "g": {"type": "graph", "graph": "sub"},
              "d": {"type": "dissolve", "a": "p", "b": "g", "t": "speed"},
              "m": {"type": "state_machine", "machine": "jump"},
              "top": {"type": "add", "a": "d", "b": "m"}},
    "output": "top",
    "graphs": {"sub": {"nodes": {"s": {"type": "scale", "input": "q", "f": 0.5},
                                 "q": {"type": "clip", "clip": "walk"}}, "output": "s"}},
    "machines": {"jump": {"initial": "stand",
                          "states": {"stand": {"clip": "walk"}, "air": {"clip": "walk", "end": "event",
                                                                       "on_enter": {"set": {"speed": 1.0}}}},
                          "transitions": [{"from": "stand", "on": "GO", "to": "air"},
                                          {"from": "air", "on": "END", "to": "stand"}]}},
}
# None of these is a name, so no mutation can make a reference name something else.
BAD_VALUES = [None, [], {}, -1, 1.5, True, {"zz": 1}]


def _paths(value, prefix=()):
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, prefix + (i,))


def _replaced(value, path, new):
    if not path:
        return new
    if isinstance(value, dict):
        return {**value, path[0]: _replaced(value[path[0]], path[1:], new)}
    copy = list(value)
    copy[path[0]] = _replaced(value[path[0]], path[1:], new)
    return copy


# Not the top-level collections: `graphs: {}` is a valid document without the subgraph,
# whose users then truly name an unknown graph; not `set:`, whose keys are names.
PATHS = [p for p in _paths(BASE) if len(p) > 1 and p[-1] != "set"]
REFERENCE_CODES = {"unknown-node", "unknown-clip", "unknown-graph", "unknown-machine", "unknown-state",
                   "unknown-name", "unknown-parameter", "unused-node"}


def test_the_base_document_of_the_property_test_is_valid():
    import json
    result = validate_text(json.dumps(BASE), file="base.json", load_assets=False)
    assert [d.code for d in result.diagnostics] == ["no-rig", "file-missing"]


@settings(max_examples=120, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(PATHS), st.sampled_from(BAD_VALUES)), min_size=1, max_size=3))
def test_schema_errors_never_bring_reference_errors_along(mutations):
    """Breaking entries of a document whose references all resolve never yields an
    'unknown …' or 'unused' verdict: each is a consequence of a dropped entry."""
    import json
    doc = BASE
    for path, new in mutations:
        try:
            doc = _replaced(doc, path, new)
        except (KeyError, IndexError, TypeError):
            continue          # an earlier mutation removed the path
    result = validate_text(json.dumps(doc), file="m.json", load_assets=False)
    for d in result.diagnostics:
        assert d.code in all_codes()
        assert d.code not in REFERENCE_CODES, d.format()
