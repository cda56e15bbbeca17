"""The document models: the design's example parses whole, every node type, and the
reader's translation of model errors into diagnostics at the exact line and column."""
from __future__ import annotations

import textwrap

import pytest

from graphrt.document import models as m
from graphrt.document.reader import read_document

# The design's example (DESIGN.md, "The document format"), completed: every name it uses
# is declared, so the document is whole.
DESIGN_EXAMPLE = textwrap.dedent("""\
    graphrt: 1                       # format version; other versions: clear error
    name: jump
    rig: rigs/hero.skel
    clips:
      stand: {source: clips/stand.anim}
      walk:  {source: clips/walk.bvh, sync: {offset: 0.12}, velocity: 1.4,
              markers: {left_foot_down: [0.12], right_foot_down: [0.62]}}
      run:   {source: clips/run.bvh, sync: {offset: 0.05}, velocity: 3.6}
      look_right: {source: clips/aim.gltf, animation: LookRight}   # glTF: which animation
      lean_right: {source: clips/aim.gltf, animation: 2}
      stand2crouch: {source: clips/stand2crouch.anim}
      crouch: {source: clips/crouch.anim}
      takeoff: {source: clips/takeoff.anim, root_motion: extract}
      float: {source: clips/float.anim}
      land: {source: clips/land.anim, events: {touch: [0.05]}}
      dead: {source: clips/dead.anim, range: [0.0, 1.5]}
    parameters:
      speed: {type: float, default: 0.0, min: 0.0, max: 6.0}
      turn:  {type: float, default: 0.0, min: -1.0, max: 1.0}
      armed: {type: bool, default: false}
      landing: {type: bool, default: false}
    events: [JUMP_PRESS, JUMP_RELEASE, DIE]
    nodes:
      walk_p: {type: clip, clip: walk}                   # end: loop is the default
      run_p:  {type: clip, clip: run}
      gait:   {type: dissolve, a: walk_p, b: run_p, t: "clamp((speed - 1.4) / 2.0, 0, 1)", sync: true}
      straight: {type: clip, clip: walk}
      right:    {type: clip, clip: lean_right}
      turn_delta: {type: subtract, a: right, b: straight}
      turned: {type: add_scale, base: gait, delta: turn_delta, f: turn}
      main:   {type: state_machine, machine: jump}
    output: main
    graphs:
      locomotion:
        nodes:
          walk_p: {type: clip, clip: walk, sync: feet}
          run_p:  {type: clip, clip: run, sync: feet}
          gait:   {type: dissolve, a: walk_p, b: run_p, t: "clamp((speed - 1.4) / 2.0, 0, 1)", sync: true}
          straight: {type: clip, clip: walk}
          right:    {type: clip, clip: lean_right}
          turn_delta: {type: subtract, a: right, b: straight}
          turned: {type: add_scale, base: gait, delta: turn_delta, f: turn}
        output: turned
    machines:
      jump:
        initial: stand
        states:
          stand:        {clip: stand}                        # a player (end: loop)
          stand2crouch: {clip: stand2crouch, end: event}     # sends END at its end
          crouch:       {clip: crouch}
          walking:      {graph: locomotion}                  # a state that is a subgraph
          air:          {machine: air}                       # a nested state machine
          land:         {clip: land, end: event, on_enter: {set: {landing: true}}}
          dead:         {clip: dead, end: hold, final: true}
        transitions:
          - {from: stand, on: JUMP_PRESS, to: stand2crouch}
          - {from: stand2crouch, on: END, to: crouch}
          - {from: crouch, on: JUMP_RELEASE, to: air}
          - {from: stand, when: "speed > 0.1", to: walking, fade: 0.25}
          - {from: walking, when: "speed < 0.1", to: stand, fade: 0.25}
          - {from: air, on: END, to: land}
          - {from: land, on: END, to: stand, fade: 0.2, curve: smoothstep}
          - {from: "*", on: DIE, to: dead, fade: 0.1}        # global transition
      air:
        initial: takeoff
        states:
          takeoff: {clip: takeoff, end: event, on_enter: {launch: 4.0, send: [JUMP_PRESS]}}
          float:   {clip: float}
          landed:  {final: true, on_exit: {set: {landing: false}}}
        transitions:
          - {from: takeoff, on: END, to: float}
          - {from: float, on: NEAR_GROUND, to: landed}
    mover:
      speed: speed
      turn_rate: "turn * 2"
      acceleration: 4.0
      deceleration: 6.0
      max_turn_rate: 3.0
      root_motion: false
      gravity: 9.81
      ground: {height: 0.0}
      near_ground: 0.3
      radius: 0.3
      walls: [{plane: {normal: [1, 0, 0], offset: 5.0}}, {box: {min: [1, 0, 1], max: [2, 2, 2]}}]
    """)


def read(text: str, name: str = "doc.yaml"):
    return read_document(textwrap.dedent(text), filename=name)


def col(line: str, fragment: str) -> int:
    """1-based column of `fragment` in `line` (expected positions are computed, not counted)."""
    assert fragment in line, (fragment, line)
    return line.index(fragment) + 1


def only(result, code: str):
    found = [d for d in result.diagnostics if d.code == code]
    assert found, f"no {code} in {[d.format() for d in result.diagnostics]}"
    return found[0]


def test_design_example_parses_whole():
    result = read(DESIGN_EXAMPLE, "jump.yaml")
    assert result.diagnostics == []
    doc = result.document
    assert doc is not None and result.ok
    assert doc.graphrt == 1 and doc.name == "jump" and doc.rig == "rigs/hero.skel"
    assert doc.clips["walk"].sync.offset == 0.12
    assert doc.clips["walk"].markers == {"left_foot_down": [0.12], "right_foot_down": [0.62]}
    assert doc.clips["look_right"].animation == "LookRight"
    assert doc.clips["lean_right"].animation == 2
    assert doc.clips["takeoff"].root_motion == "extract"
    assert doc.clips["stand"].root_motion == "none"
    assert doc.clips["dead"].range == [0.0, 1.5]
    assert doc.parameters["armed"].type == "bool" and doc.parameters["armed"].default is False
    assert doc.events == ["JUMP_PRESS", "JUMP_RELEASE", "DIE"]
    gait = doc.nodes["gait"]
    assert isinstance(gait, m.DissolveNode) and gait.sync is True
    assert gait.t == "clamp((speed - 1.4) / 2.0, 0, 1)"
    assert isinstance(doc.nodes["turned"], m.AddScaleNode) and doc.nodes["turned"].f == "turn"
    assert doc.nodes["walk_p"].end == "loop" and doc.nodes["walk_p"].rate == 1.0
    assert doc.graphs["locomotion"].output == "turned"
    jump = doc.machines["jump"]
    assert jump.initial == "stand"
    first = jump.transitions[0]
    assert (first.from_, first.on, first.to, first.fade) == ("stand", "JUMP_PRESS", "stand2crouch", None)
    assert jump.transitions[-1].from_ == "*" and jump.transitions[-1].fade == 0.1
    assert jump.transitions[6].curve == "smoothstep"
    assert jump.states["stand2crouch"].end == "event" and jump.states["stand2crouch"].event == "END"
    assert jump.states["air"].machine == "air" and jump.states["walking"].graph == "locomotion"
    assert jump.states["land"].on_enter.set == {"landing": True}
    assert jump.states["dead"].final is True
    takeoff = doc.machines["air"].states["takeoff"]
    assert takeoff.on_enter.launch == 4.0 and takeoff.on_enter.send == ["JUMP_PRESS"]
    assert doc.mover.walls[0].plane.normal == [1, 0, 0]
    assert doc.mover.walls[1].box.max == [2, 2, 2]
    assert doc.mover.turn_rate == "turn * 2" and doc.mover.ground.height == 0.0


def test_design_example_marks_point_at_values():
    result = read(DESIGN_EXAMPLE, "jump.yaml")
    lines = DESIGN_EXAMPLE.splitlines()
    for path, text in [(("machines", "jump", "transitions", 0, "on"), "JUMP_PRESS"),
                       (("nodes", "gait", "t"), '"clamp('),
                       (("clips", "walk", "markers", "right_foot_down", 0), "0.62")]:
        mark = result.marks.value(path)
        assert lines[mark.line - 1][mark.column - 1:].startswith(text), path


MINIMAL_NODES = {
    "clip": "{type: clip, clip: walk, rate: 0.5, paused: false, start: 0.2, end: event, event: DONE, sync: feet}",
    "pose": "{type: pose, clip: walk, time: 0.5}",
    "dissolve": "{type: dissolve, a: x, b: y, t: 0.5, sync: true}",
    "add": "{type: add, a: x, b: y}",
    "subtract": "{type: subtract, a: x, b: y}",
    "scale": "{type: scale, input: x, f: 0.5}",
    "add_scale": "{type: add_scale, base: x, delta: y, f: turn}",
    "bilinear": "{type: bilinear, inputs: [a, b, c, d], s: 0.2, t: 0.7}",
    "trilinear": "{type: trilinear, inputs: [a, b, c, d, e, f, g, h], s: 0, t: 1, u: 0.5}",
    "blendspace": "{type: blendspace, samples: [{at: [0, 0], input: a}, {at: [1, 0], input: b}], x: speed, y: 0.0}",
    "combine": "{type: combine, base: x, parts: [{input: y, mask: upper}, {input: z, mask: ['arm_*'], weight: 0.5}]}",
    "mirror": "{type: mirror, input: x}",
    "clamp": "{type: clamp, input: x}",
    "graph": "{type: graph, graph: locomotion}",
    "state_machine": "{type: state_machine, machine: jump}",
}


def test_node_types_are_the_design_table():
    assert m.NODE_TYPES == ("clip", "pose", "dissolve", "add", "subtract", "scale", "add_scale",
                            "bilinear", "trilinear", "blendspace", "combine", "mirror", "clamp",
                            "graph", "state_machine")
    assert set(MINIMAL_NODES) == set(m.NODE_TYPES) == set(m.NODE_MODELS)


@pytest.mark.parametrize("kind", m.NODE_TYPES)
def test_every_node_type_parses_to_its_model(kind):
    result = read(f"graphrt: 1\nnodes:\n  n: {MINIMAL_NODES[kind]}\noutput: n\n")
    assert result.diagnostics == []
    node = result.document.nodes["n"]
    assert type(node) is m.NODE_MODELS[kind] and node.type == kind


def test_node_fields_keep_their_values():
    result = read("graphrt: 1\nnodes:\n" + "".join(f"  {k}: {v}\n" for k, v in MINIMAL_NODES.items())
                  + "output: clip\n")
    nodes = result.document.nodes
    assert nodes["clip"].end == "event" and nodes["clip"].event == "DONE" and nodes["clip"].sync == "feet"
    assert nodes["clip"].start == 0.2 and nodes["clip"].paused is False
    assert nodes["bilinear"].inputs == ["a", "b", "c", "d"]
    assert [s.at for s in nodes["blendspace"].samples] == [[0, 0], [1, 0]]
    assert nodes["combine"].parts[0].mask == "upper" and nodes["combine"].parts[1].mask == ["arm_*"]
    assert nodes["combine"].parts[1].weight == 0.5 and nodes["combine"].parts[0].weight == 1.0
    assert nodes["pose"].time == 0.5


@pytest.mark.parametrize("node, key, hint", [
    ("{type: clip, clip: walk, rat: 2}", "rat", "did you mean 'rate'?"),
    ("{type: dissolve, a: x, b: y, t: 0.5, synk: true}", "synk", "did you mean 'sync'?"),
    ("{type: mirror, input: x, inputs: [y]}", "inputs", "did you mean 'input'?"),
])
def test_unknown_node_keys_are_errors_at_the_key(node, key, hint):
    line = f"  n: {node}"
    result = read(f"graphrt: 1\nnodes:\n{line}\noutput: n\n")
    diag = only(result, "unknown-key")
    assert (diag.line, diag.column) == (3, col(line, key + ":"))
    assert diag.path == ("nodes", "n", key) and diag.hint == hint
    assert result.document is None and not result.ok


def test_unknown_keys_everywhere_are_reported_at_once():
    result = read("""\
        graphrt: 1
        nmae: x
        clips:
          walk: {source: w.anim, sync: {ofset: 0.1}}
        nodes:
          n: {type: clip, clip: walk}
        output: n
        machines:
          m:
            initial: a
            states:
              a: {clip: walk, on_entre: {}}
            transitions:
              - {from: a, on: X, to: a, fdae: 0.1}
        """)
    got = {(d.code, d.line, d.column, d.hint) for d in result.diagnostics}
    text = result.source_text.splitlines()
    assert got == {
        ("unknown-key", 2, 1, "did you mean 'name'?"),
        ("unknown-key", 4, col(text[3], "ofset"), "did you mean 'offset'?"),
        ("unknown-key", 12, col(text[11], "on_entre"), "did you mean 'on_enter'?"),
        ("unknown-key", 14, col(text[13], "fdae"), "did you mean 'fade'?"),
    }


def test_version_errors():
    diag = only(read("graphrt: 2\nnodes: {}\n"), "unsupported-version")
    assert (diag.line, diag.column) == (1, 10) and "version 2" in diag.message
    diag = only(read("graphrt: '1'\n"), "unsupported-version")
    assert "the string '1'" in diag.message
    diag = only(read("graphrt: 1.5\n"), "unsupported-version")
    assert "1.5" in diag.message
    diag = only(read("name: x\nnodes: {}\n"), "missing-key")
    assert "graphrt" in diag.message and diag.hint == "start the document with `graphrt: 1`"
    # A wrong version stops there: the rest may follow another format.
    assert [d.code for d in read("graphrt: 3\nwhatever: 1\n").diagnostics] == ["unsupported-version"]


@pytest.mark.parametrize("line2, code, at, words", [
    ("  n: {type: clip, clip: walk, rate: [1]}", "wrong-type", "[1]", "expected a number, true/false or an expression string"),
    ("  n: {type: clip, clip: 5}", "wrong-type", "5", "expected a string, got the number 5"),
    ("  n: {type: clip, clip: walk, end: lop}", "bad-value", "lop", "got the string 'lop'"),
    ("  n: {type: dissolve, a: x, b: y, t: 1, sync: yes}", "wrong-type", "yes", "expected true or false, got the string 'yes'"),
    ("  n: {type: bilinear, inputs: [a, b], s: 0, t: 0}", "bad-value", "[a, b]", "expected at least 4 items, got 2"),
    ("  n: {type: combine, parts: [{input: a, mask: 5}]}", "wrong-type", "5", "expected a string or a list, got the number 5"),
    ("  n: {type: disolve, a: x, b: y, t: 1}", "unknown-node-type", "disolve", "unknown node type 'disolve'"),
    ("  n: {clip: walk}", "missing-key", "{", "missing key 'type'"),
    ("  n: {type: clip}", "missing-key", "{", "missing key 'clip' in clip node 'n'"),
    ("  n: {type: pose, rest: true, clip: walk}", "conflicting-keys", "clip:", "not `rest` and `clip`"),
    ("  n: {type: pose}", "missing-key", "{", "give one of `rest`, `clip`, `values`"),
    ("  n: [clip, walk]", "wrong-type", "[", "expected a mapping (a node: {type: …}), got a list"),
])
def test_node_value_errors_point_at_the_value(line2, code, at, words):
    result = read(f"graphrt: 1\nnodes:\n{line2}\noutput: n\n")
    diag = only(result, code)
    assert (diag.line, diag.column) == (3, col(line2, at)), diag.format()
    assert words in diag.message, diag.format()
    assert len(result.diagnostics) == 1, [d.format() for d in result.diagnostics]


def test_unknown_node_type_suggests_the_right_one():
    diag = only(read("graphrt: 1\nnodes:\n  n: {type: state-machine, machine: m}\noutput: n\n"),
                "unknown-node-type")
    assert diag.hint == "did you mean 'state_machine'?"


def test_transition_and_state_rules():
    result = read("""\
        graphrt: 1
        nodes: {m: {type: state_machine, machine: j}}
        output: m
        machines:
          j:
            initial: a
            states:
              a: {clip: x, graph: g}
              b: {machine: n, history: true}
            transitions:
              - {from: a, to: b}
              - {from: a, on: GO, to: b, fade: -0.5, curve: cubic}
        """)
    got = sorted((d.code, d.line, d.column) for d in result.diagnostics)
    text = result.source_text.splitlines()
    assert got == [("bad-value", 12, col(text[11], "-0.5")), ("bad-value", 12, col(text[11], "cubic")),
                   ("conflicting-keys", 8, col(text[7], "graph:")), ("missing-key", 11, col(text[10], "{"))]
    messages = " | ".join(d.message for d in result.diagnostics)
    assert "transition #0 of machine 'j'" in messages and "state 'a' of machine 'j'" in messages


def test_parameter_names_must_be_identifiers():
    diag = only(read("graphrt: 1\nparameters:\n  my-speed: {type: float}\nnodes: {n: {type: pose, rest: true}}\noutput: n\n"),
                "bad-value")
    assert diag.line == 3 and "not a valid name" in diag.message


def test_a_bool_parameter_takes_no_range():
    """`min`/`max` on a bool would be ignored; it is an error at the key instead."""
    line = "  armed: {type: bool, default: false, max: 1}"
    result = read(f"graphrt: 1\nparameters:\n{line}\nnodes: {{n: {{type: pose, rest: true}}}}\noutput: n\n")
    diag = only(result, "conflicting-keys")
    assert (diag.line, diag.column) == (3, col(line, "max"))
    assert "`max`: a range is for float and int parameters" in diag.message and "'armed'" in diag.message
    assert read("graphrt: 1\nparameters:\n  n: {type: int, min: 0, max: 3}\n"
                "nodes: {n: {type: pose, rest: true}}\noutput: n\n").ok


def test_inline_rig_and_rig_file_forms():
    result = read("""\
        graphrt: 1
        rig:
          joints:
            root: {channels: [tx, ty, tz, rx, ry, rz]}
            arm_l: {parent: root, offset: [0.2, 1.4, 0], channels: [rz], limits: {rz: [0, 2.5]}}
            arm_r: {parent: root, offset: [-0.2, 1.4, 0], channels: [quat]}
          floats:
            blink: {kind: scalar, min: 0, max: 1}
          masks: {arms: ['arm_*']}
          mirror: {pairs: {arm_l: arm_r}, signs: {root.rz: -1}}
        nodes: {n: {type: pose, rest: true}}
        output: n
        """)
    assert result.diagnostics == []
    rig = result.document.rig
    assert isinstance(rig, m.RigSpec)
    assert rig.joints["arm_l"].parent == "root" and rig.joints["arm_l"].limits == {"rz": [0, 2.5]}
    assert rig.joints["root"].euler_order == "zyx" and rig.joints["arm_r"].channels == ["quat"]
    assert rig.floats["blink"].max == 1 and rig.mirror.signs == {"root.rz": -1}
    result = read("graphrt: 1\nrig: {source: cmu.bvh, scale: 0.056444, quaternions: true}\n"
                  "nodes: {n: {type: pose, rest: true}}\noutput: n\n")
    assert isinstance(result.document.rig, m.RigFileSpec) and result.document.rig.scale == 0.056444
    diag = only(read("graphrt: 1\nrig:\n  joints:\n    root: {chanels: [tx]}\nnodes: {n: {type: pose, rest: true}}\noutput: n\n"),
                "unknown-key")
    assert (diag.line, diag.column, diag.hint) == (4, col("    root: {chanels: [tx]}", "chanels"),
                                                   "did you mean 'channels'?")


def test_json_schema_key_is_allowed_in_json():
    text = '{"$schema": "../schemas/graph.schema.json", "graphrt": 1,\n "nodes": {"n": {"type": "pose", "rest": true}}, "output": "n"}'
    result = read_document(text, filename="g.json")
    assert result.diagnostics == [] and result.document.schema_ == "../schemas/graph.schema.json"


def test_strict_values_are_not_coerced():
    line = "clips: {w: {source: w.anim, velocity: '1.4'}}"
    result = read(f"graphrt: 1\n{line}\nnodes: {{n: {{type: pose, rest: true}}}}\noutput: n\n")
    diag = only(result, "wrong-type")
    assert (diag.line, diag.column) == (2, col(line, "'1.4'")) and "the string '1.4'" in diag.message


def test_keys_of_other_node_types_are_named():
    diag = only(read("graphrt: 1\nnodes:\n  n: {type: dissolve, a: x, b: y, t: 1, input: z}\noutput: n\n"),
                "unknown-key")
    assert diag.hint == "`input` is a key of scale, mirror, clamp nodes"


def test_int_parameter_defaults_stay_ints():
    result = read("graphrt: 1\nparameters: {lane: {type: int, default: 2, min: 0, max: 3}}\n"
                  "nodes: {n: {type: pose, rest: true}}\noutput: n\n")
    default = result.document.parameters["lane"].default
    assert default == 2 and type(default) is int


def test_every_code_the_reader_emits_is_catalogued():
    import re
    from pathlib import Path

    from graphrt.document import codes

    source = "".join((Path(m.__file__).parent / name).read_text()
                     for name in ("reader.py", "yamlmarks.py", "expr.py"))
    emitted = set(re.findall(r'(?:Problem|Diagnostic|ExprError|_failed)\(\s*"([a-z0-9-]+)"', source))
    emitted |= set(re.findall(r'code = "([a-z0-9-]+)"', source))
    assert len(emitted) >= 25
    assert emitted <= set(codes.CODES), emitted - set(codes.CODES)
    for code, info in codes.CODES.items():
        assert info.summary and f"[{code}]" in info.example, code


def big_document(n_nodes: int = 200) -> str:
    """A document with `n_nodes` graph nodes (clips, a dissolve chain, a machine): the
    benchmark size of issue 3. Also used by the reading benchmark in the closing notes."""
    lines = ["# yaml-language-server: $schema=../schemas/graph.schema.json", "graphrt: 1",
             "name: big", "rig: rigs/hero.skel", "clips:"]
    lines += [f"  c{i}: {{source: clips/c{i}.anim, sync: {{offset: 0.1}}, velocity: 1.4, "
              f"markers: {{left_foot_down: [0.12], right_foot_down: [0.62]}}}}" for i in range(20)]
    lines += ["parameters:", "  speed: {type: float, default: 0.0, min: 0.0, max: 6.0}",
              "  armed: {type: bool, default: false}", "events: [JUMP_PRESS, DIE]", "nodes:"]
    players = n_nodes // 2
    lines += [f"  p{i}: {{type: clip, clip: c{i % 20}, rate: 1.0, end: loop}}" for i in range(players)]
    for i in range(n_nodes - players - 1):
        a = "p0" if i == 0 else f"d{i - 1}"
        lines.append(f'  d{i}: {{type: dissolve, a: {a}, b: p{(i + 1) % players}, '
                     f't: "clamp((speed - 1.4) / 2.0, 0, 1)", sync: true}}')
    lines += ["  main: {type: state_machine, machine: m}", "output: main", "machines:", "  m:",
              "    initial: s0", "    states:"]
    lines += [f"      s{i}: {{clip: c{i}, end: event, on_enter: {{set: {{speed: 1.0}}}}}}" for i in range(10)]
    lines.append("    transitions:")
    for i in range(10):
        lines.append(f"      - {{from: s{i}, on: END, to: s{(i + 1) % 10}, fade: 0.2}}")
        lines.append(f'      - {{from: s{i}, when: "speed < 0.1", to: s0, fade: 0.25}}')
    return "\n".join(lines) + "\n"


def test_a_200_node_document_reads_with_a_mark_for_every_node():
    text = big_document(200)
    result = read(text, "big.yaml")
    assert result.ok and len(result.document.nodes) == 200
    lines = text.splitlines()
    for name in result.document.nodes:
        mark = result.marks.key(("nodes", name))
        assert lines[mark.line - 1][mark.column - 1:].startswith(f"{name}:")


def test_yaml11_booleans_get_a_hint_and_a_bool_default_expects_only_a_boolean():
    """Review R6 C11: `yes`/`on` where a boolean goes say why they are strings; a bool
    parameter's default is not offered 'an integer or a number'."""
    result = read_document(textwrap.dedent("""\
        graphrt: 1
        parameters:
          armed: {type: bool, default: yes}
          level: {type: float, default: on}
        nodes:
          a: {type: pose, rest: true}
          b: {type: mirror, input: a}
          o: {type: dissolve, a: a, b: b, t: 0.5, sync: no}
        output: o
        """), filename="g.yaml")
    got = {d.line: (d.code, d.message, d.hint) for d in result.diagnostics}
    assert got[3] == ("wrong-type", "`default`: expected true or false, got the string 'yes'",
                      "the format reads YAML 1.2, where 'yes' is a string, not a boolean as in YAML 1.1: "
                      "write true or false")
    assert got[4][1] == "`default`: expected true or false, an integer or a number, got the string 'on'"
    assert "YAML 1.2, where 'on' is a string" in got[4][2]
    assert got[8][1] == "`sync`: expected true or false, got the string 'no'" and "YAML 1.1" in got[8][2]
    assert set(got) == {3, 4, 8}
