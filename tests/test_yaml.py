"""YAML 1.2 core-schema reading, strict JSON, and the marks side table."""
from __future__ import annotations

import math
import textwrap

import pytest
import yaml

from graphrt.document import yamlmarks
from graphrt.document.reader import read_document
from graphrt.document.yamlmarks import Mark, parse_json, parse_yaml, resolve_plain


def data_of(text: str):
    parsed = parse_yaml(text)
    assert parsed.problems == [], parsed.problems
    return parsed.data


@pytest.mark.parametrize("word", ["on", "off", "yes", "no", "y", "n", "Y", "N", "On", "OFF",
                                  "Yes", "NO"])
def test_yaml11_booleans_are_strings(word):
    assert data_of(f"{word}: {word}\n") == {word: word}


@pytest.mark.parametrize("word, value", [("true", True), ("True", True), ("TRUE", True),
                                         ("false", False), ("False", False), ("FALSE", False)])
def test_core_schema_booleans(word, value):
    assert data_of(f"k: {word}\n")["k"] is value


@pytest.mark.parametrize("text, value", [
    ("0", 0), ("-12", -12), ("+7", 7), ("0o17", 15), ("0x1F", 31), ("1.5", 1.5),
    ("-.5", -0.5), ("1e3", 1000.0), ("2.", 2.0), (".inf", math.inf), ("-.Inf", -math.inf),
    ("~", None), ("null", None), ("NULL", None), ("", None),
    ("1_000", "1_000"), ("0b101", "0b101"), ("1:30", "1:30"), ("TRUE_", "TRUE_"), ("nul", "nul"),
    ("tRUE", "tRUE"), ("012", 12), ("x1", "x1"), ("-", "-"), (".", "."),
])
def test_core_schema_scalars(text, value):
    got = resolve_plain(text)
    assert got == value and type(got) is type(value)
    assert math.isnan(resolve_plain(".nan"))


def test_quoted_and_tagged_scalars_are_strings_or_their_tag():
    assert data_of("a: '1'\nb: \"true\"\nc: !!str 2\nd: !!float 3\ne: !!int '4'\nf: ! 5\n") == {
        "a": "1", "b": "true", "c": "2", "d": 3.0, "e": 4, "f": "5"}
    assert isinstance(data_of("d: !!float 3\n")["d"], float)


def test_keys_are_strings_as_written():
    assert data_of("1: a\ntrue: b\nnull: c\n1.50: d\n") == {"1": "a", "true": "b", "null": "c", "1.50": "d"}


def test_transition_on_key_reads_as_the_design_means():
    result = read_document("graphrt: 1\nnodes: {m: {type: state_machine, machine: j}}\noutput: m\n"
                           "machines:\n  j:\n    initial: stand\n    states: {stand: {}, jump: {}}\n"
                           "    transitions:\n      - {from: stand, on: JUMP_PRESS, to: jump}\n",
                           filename="t.yaml")
    assert result.ok, [d.format() for d in result.diagnostics]
    transition = result.document.machines["j"].transitions[0]
    assert (transition.from_, transition.on, transition.to) == ("stand", "JUMP_PRESS", "jump")


def test_marks_of_block_and_flow_values_and_keys():
    text = textwrap.dedent("""\
        graphrt: 1
        clips:
          walk: {source: w.anim, markers: {down: [0.1, 0.6]}}
        list:
          - first
          -   second: 2
              third: "x y"
        """)
    parsed = parse_yaml(text)
    marks = parsed.marks
    assert marks.value(()) == Mark(1, 1)
    assert marks.key(("graphrt",)) == Mark(1, 1) and marks.value(("graphrt",)) == Mark(1, 10)
    assert marks.value(("clips",)) == Mark(3, 3)          # a block mapping starts at its first key
    assert marks.key(("clips", "walk")) == Mark(3, 3)
    assert marks.value(("clips", "walk")) == Mark(3, 9)
    assert marks.key(("clips", "walk", "source")) == Mark(3, 10)
    assert marks.value(("clips", "walk", "source")) == Mark(3, 18)
    assert marks.value(("clips", "walk", "markers", "down", 1)) == Mark(3, text.splitlines()[2].index("0.6") + 1)
    assert marks.value(("list", 0)) == Mark(5, 5)
    assert marks.value(("list", 1)) == Mark(6, 7)
    assert marks.key(("list", 1, "third")) == Mark(7, 7)
    assert marks.value(("list", 1, "third")) == Mark(7, 14)
    assert marks.key(("list", 0)) is None
    for path in marks.paths():                             # every value mark is where its text is
        value = parsed.data
        for part in path:
            value = value[part]
        if isinstance(value, (int, float, str)) and not isinstance(value, bool):
            line, column = marks.value(path)
            rest = text.splitlines()[line - 1][column - 1:].lstrip('"')
            assert rest.startswith(str(value) if not isinstance(value, float) else str(value)[:3]), path


def test_locate_falls_back_to_the_nearest_ancestor():
    marks = parse_yaml("a:\n  b: {c: 1}\n").marks
    assert marks.locate(("a", "b", "zzz", 3)) == Mark(2, 6)
    assert marks.locate(("nope",)) == Mark(1, 1)
    assert marks.locate(("a", "b", "c"), key=True) == Mark(2, 7)
    assert yamlmarks.Marks().locate(("x",)) == yamlmarks.NO_MARK


def test_within_maps_string_offsets_to_file_columns():
    text = 'a: clamp(x, 0, 1)\nb: "clamp(y, 0, 1)"\nc: \'min(z, 1)\'\n'
    marks = parse_yaml(text).marks
    lines = text.splitlines()
    for path, line, name in [(("a",), 1, "x"), (("b",), 2, "y"), (("c",), 3, "z")]:
        expr = parse_yaml(text).data[path[0]]
        mark = marks.within(path, expr.index(name))
        assert mark.line == line and lines[line - 1][mark.column - 1] == name


def test_anchors_and_aliases_share_values_and_mark_the_alias():
    parsed = parse_yaml("base: &b {source: w.anim, velocity: 1.4}\nrun: *b\nlist: [&n 3, *n]\n")
    assert parsed.problems == []
    assert parsed.data["run"] == {"source": "w.anim", "velocity": 1.4}
    assert parsed.data["list"] == [3, 3]
    assert parsed.marks.value(("run",)) == Mark(2, 6)


def test_duplicate_keys_in_yaml():
    parsed = parse_yaml("a: 1\nb:\n  c: 1\n  c: 2\na: 3\n")
    got = [(p.code, p.line, p.column, p.path) for p in parsed.problems]
    assert got == [("duplicate-key", 4, 3, ("b", "c")), ("duplicate-key", 5, 1, ("a",))]
    assert "first at line 3" in parsed.problems[0].message
    assert parsed.data == {"a": 1, "b": {"c": 1}}          # the first one is kept
    assert parsed.marks.value(("a",)) == Mark(1, 4)


def test_duplicate_keys_inside_a_dropped_duplicate_do_not_disturb_marks():
    parsed = parse_yaml("a: {x: 1}\na: {x: 2, y: 3}\n")
    assert [p.code for p in parsed.problems] == ["duplicate-key"]
    assert parsed.data == {"a": {"x": 1}}
    assert parsed.marks.value(("a", "x")) == Mark(1, 8) and ("a", "y") not in parsed.marks


def test_duplicate_keys_reach_the_reader_as_diagnostics():
    result = read_document("graphrt: 1\nnodes: {n: {type: pose, rest: true}}\noutput: n\noutput: m\n",
                           filename="d.yaml")
    assert [(d.code, d.line, d.column) for d in result.diagnostics] == [("duplicate-key", 4, 1)]
    assert result.document is None


def test_json_values_and_marks():
    text = '{"graphrt": 1,\n  "nodes": {"n": {"type": "pose", "rest": true}},\n  "list": [1.5, -2, null, "a\\u00e9"]\n}'
    parsed = parse_json(text)
    assert parsed.problems == []
    assert parsed.data == {"graphrt": 1, "nodes": {"n": {"type": "pose", "rest": True}},
                           "list": [1.5, -2, None, "aé"]}
    assert type(parsed.data["list"][1]) is int
    marks = parsed.marks
    assert marks.key(("graphrt",)) == Mark(1, 2) and marks.value(("graphrt",)) == Mark(1, 13)
    lines = text.splitlines()
    assert marks.key(("nodes", "n", "rest")) == Mark(2, lines[1].index('"rest"') + 1)
    assert marks.value(("nodes", "n", "rest")) == Mark(2, lines[1].index("true") + 1)
    assert marks.value(("list", 3)) == Mark(3, lines[2].index('"a') + 1)
    assert marks.within(("list", 3), 1) == Mark(3, lines[2].index('"a') + 3)   # inside the quotes


def test_json_duplicate_keys():
    parsed = parse_json('{"a": 1,\n "a": 2}')
    assert [(p.code, p.line, p.column) for p in parsed.problems] == [("duplicate-key", 2, 2)]


@pytest.mark.parametrize("text, line, column, words", [
    ('{"a": 1,}', 1, 9, "trailing comma"),
    ('{"a": [1, 2,]}', 1, 13, "trailing comma"),
    ("{'a': 1}", 1, 2, "double quotes"),
    ('{"a": NaN}', 1, 7, "expected a value"),
    ('{"a": 1} // c', 1, 10, "after the document"),
    ('{"a": 1\n "b": 2}', 2, 2, "expected ',' or '}'"),
    ('{"a": "x\ty"}', 1, 9, "control character"),
    ('{"a": 01}', 1, 8, "expected ',' or '}'"),
    ('[1, 2', 1, 6, "end of the document"),
    ('{"a": tru}', 1, 7, "expected a value"),
])
def test_strict_json_errors(text, line, column, words):
    parsed = parse_json(text)
    assert parsed.data is None
    problem = parsed.problems[-1]
    assert (problem.code, problem.line, problem.column) == ("json-syntax", line, column), problem
    assert words in problem.message or words in (problem.hint or ""), problem


def test_json_file_is_read_as_json_with_marks(tmp_path):
    path = tmp_path / "g.json"
    first = '{"graphrt": 1, "nodes": {"n": {"type": "pose", "rest": true, "bogus": 1}},'
    path.write_text(first + '\n "output": "n"}')
    result = read_document(path)
    assert result.format == "json"
    assert [(d.code, d.line, d.column) for d in result.diagnostics] == [
        ("unknown-key", 1, first.index('"bogus"') + 1)]


def test_yaml_syntax_errors_have_positions():
    parsed = parse_yaml("a: [1, 2\nb: 3\n")
    assert parsed.problems[0].code == "yaml-syntax" and parsed.problems[0].line == 2
    parsed = parse_yaml("a:\n\tb: 1\n")
    assert parsed.problems[0].code == "yaml-syntax" and "tabs" in parsed.problems[0].hint


def test_refused_tags_never_construct_objects():
    for text in ["a: !!python/object/apply:os.system ['echo hi']\n", "a: !custom 1\n",
                 "a: !!set {x}\n", "a: !!binary aGk=\n"]:
        parsed = parse_yaml(text)
        assert parsed.data is None and parsed.problems[0].code == "unknown-tag", text


def test_pure_python_fallback_reads_the_same(monkeypatch):
    text = "graphrt: 1\nclips:\n  walk: {source: w.anim, markers: {down: [0.1]}}\nx: [on, off, yes, true, 0x10]\n"
    fast = parse_yaml(text)
    monkeypatch.setattr(yamlmarks, "_EventParser", lambda t: yaml.SafeLoader(t))
    slow = parse_yaml(text)
    assert slow.data == fast.data == {"graphrt": 1, "clips": {"walk": {"source": "w.anim",
                                      "markers": {"down": [0.1]}}}, "x": ["on", "off", "yes", True, 16]}
    assert slow.marks._values == fast.marks._values and slow.marks._keys == fast.marks._keys
    assert [p.code for p in parse_yaml("a: [1\n").problems] == ["yaml-syntax"]


def test_multiple_documents_are_refused():
    parsed = parse_yaml("graphrt: 1\n---\ngraphrt: 1\n")
    assert parsed.problems[0].code == "multiple-documents" and parsed.problems[0].line == 2


def test_byte_order_mark_is_not_content():
    for name, text in [("b.json", '\ufeff{"graphrt": 1, "nodes": {"n": {"type": "pose", "rest": true}}, "output": "n"}'),
                       ("b.yaml", "\ufeffgraphrt: 1\nnodes: {n: {type: pose, rest: true}}\noutput: n\n")]:
        result = read_document(text, filename=name)
        assert result.ok, [d.format() for d in result.diagnostics]
        assert result.marks.key(("graphrt",)).column in (1, 2)


def test_package_exports():
    import graphrt.document as D
    assert D.read_document is read_document and D.Mark is Mark
    assert D.Limits().max_depth == D.DEFAULT_LIMITS.max_depth


def test_reading_leaves_the_garbage_collector_as_it_was():
    import gc
    assert gc.isenabled()
    read_document("graphrt: 1\nnodes: {n: {type: pose, rest: true}}\noutput: n\n", filename="g.yaml")
    assert gc.isenabled()
    gc.disable()
    try:
        read_document("graphrt: [\n", filename="g.yaml")
        assert not gc.isenabled()
    finally:
        gc.enable()
