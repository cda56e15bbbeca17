"""Bad input never escapes as a traceback or a hang: each kind gets one clear diagnostic.

Every bad file is generated here, in tmp_path, and read through `read_document` (the path
the validator, the runtime loader and the CLI all take).
"""
from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graphrt.diagnostics import Diagnostic, GraphError
from graphrt.document.limits import DEFAULT_LIMITS, Limits
from graphrt.document.reader import read_document

GOOD = ("graphrt: 1\nclips:\n  walk: {source: walk.anim}\nparameters:\n  speed: {type: float}\n"
        "nodes:\n  p: {type: clip, clip: walk, rate: \"speed / 2\"}\noutput: p\n")


def read_file(tmp_path, name: str, content: bytes | str, **kw):
    path = tmp_path / name
    if isinstance(content, str):
        content = content.encode("utf-8")
    path.write_bytes(content)
    return read_document(path, **kw)


def single(result, code: str) -> Diagnostic:
    codes = [d.code for d in result.diagnostics]
    assert codes == [code], [d.format() for d in result.diagnostics]
    assert result.document is None and not result.ok
    with pytest.raises(GraphError) as info:
        result.raise_for_errors()
    assert info.value.errors[0].code == code
    return result.diagnostics[0]


def test_the_good_document_reads(tmp_path):
    assert read_file(tmp_path, "good.yaml", GOOD).ok


def test_malformed_yaml(tmp_path):
    diag = single(read_file(tmp_path, "bad.yaml", "graphrt: 1\nnodes:\n  p: {type: clip, clip: walk\noutput: p\n"),
                  "yaml-syntax")
    assert diag.line == 4 and diag.file.endswith("bad.yaml")
    assert diag.format().startswith(f"{diag.file}:4:")


@pytest.mark.parametrize("levels, width", [(9, 9), (30, 2)])
def test_alias_bomb(tmp_path, levels, width):
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    diag = single(read_file(tmp_path, "bomb.yaml", "\n".join(lines) + "\n"), "alias-bomb")
    assert diag.line > 1 and "alias" in diag.message


def test_too_many_aliases(tmp_path):
    text = "graphrt: 1\nx: &x 1\nys: [" + ", ".join(["*x"] * (DEFAULT_LIMITS.max_aliases + 1)) + "]\n"
    diag = single(read_file(tmp_path, "aliases.yaml", text), "too-many-aliases")
    assert diag.line == 3


def test_recursive_and_undefined_aliases(tmp_path):
    single(read_file(tmp_path, "rec.yaml", "a: &a [1, *a]\n"), "recursive-alias")
    single(read_file(tmp_path, "undef.yaml", "a: *nowhere\n"), "undefined-alias")


@pytest.mark.parametrize("make", [
    lambda n: "a: " + "[" * n + "]" * n + "\n",
    lambda n: "a: " + "{b: " * n + "1" + "}" * n + "\n",
    lambda n: "".join(f"{' ' * i}k{i}:\n" for i in range(n // 2)) + " " * (n // 2) + "v: 1\n",
    lambda n: "".join(f"{' ' * i}- \n" for i in range(n // 2)),
])
def test_nesting_thousands_deep(tmp_path, make):
    diag = single(read_file(tmp_path, "deep.yaml", make(5000)), "too-deep")
    assert diag.line >= 1 and diag.column >= 1


def test_nesting_past_our_limit_but_within_libyaml(tmp_path):
    diag = single(read_file(tmp_path, "deep.yaml", "a: " + "[" * 100 + "]" * 100 + "\n"), "too-deep")
    assert (diag.line, diag.column) == (1, 4 + DEFAULT_LIMITS.max_depth - 1)
    assert str(DEFAULT_LIMITS.max_depth) in diag.message


def test_nesting_thousands_deep_json(tmp_path):
    single(read_file(tmp_path, "deep.json", '{"a": ' + "[" * 100_000 + "]" * 100_000 + "}"), "too-deep")


def test_fifty_megabytes_is_refused_before_reading(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as handle:         # a sparse file: the size is checked, not the content
        handle.truncate(50 * 1024 * 1024)
    diag = single(read_document(path), "too-large")
    assert "52,428,800 bytes" in diag.message
    assert single(read_document("x" * (DEFAULT_LIMITS.max_bytes + 1), filename="big.yaml"),
                  "too-large")


def test_a_real_fifty_megabyte_yaml_is_refused(tmp_path):
    block = ("# padding " + "x" * 1013 + "\n").encode()
    with open(tmp_path / "padded.yaml", "wb") as handle:
        handle.write(GOOD.encode())
        for _ in range(50 * 1024):
            handle.write(block)
    single(read_document(tmp_path / "padded.yaml"), "too-large")


@pytest.mark.parametrize("content", [
    bytes(range(256)) * 16,
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + os.urandom(512),
    b"graphrt: 1\n\x00\x00\x00",
])
def test_binary_garbage(tmp_path, content):
    diag = single(read_file(tmp_path, "garbage.yaml", content), "binary-file")
    assert diag.offset == content.index(b"\x00")


def test_invalid_utf8(tmp_path):
    diag = single(read_file(tmp_path, "latin1.yaml", "graphrt: 1\nname: café\n".encode("latin-1")),
                  "invalid-utf8")
    assert (diag.line, diag.column) == (2, 10) and "0xe9" in diag.message


def test_control_characters(tmp_path):
    diag = single(read_file(tmp_path, "ctrl.yaml", "graphrt: 1\nname: a\x07b\n"), "yaml-syntax")
    assert diag.line == 2 and "U+0007" in diag.message


def test_utf16_with_bom_is_read(tmp_path):
    assert read_file(tmp_path, "utf16.yaml", GOOD.encode("utf-16")).ok
    assert read_file(tmp_path, "bom.yaml", b"\xef\xbb\xbf" + GOOD.encode()).ok


def test_duplicate_keys(tmp_path):
    text = GOOD + "output: q\n"
    diag = single(read_file(tmp_path, "dup.yaml", text), "duplicate-key")
    assert diag.line == 9 and "first at line 8" in diag.message
    result = read_file(tmp_path, "dup.json", '{"graphrt": 1, "graphrt": 1, "nodes": {"n": '
                                             '{"type": "pose", "rest": true}}, "output": "n"}')
    diag = single(result, "duplicate-key")
    assert (diag.line, diag.column) == (1, 16)


def test_merge_keys_are_named_in_the_error(tmp_path):
    """`<<: *base` (YAML 1.1 merge) is not read; the error says so instead of leaving the
    user to wonder why 'type' is missing from a node that merged it in."""
    text = ("graphrt: 1\nclips:\n  walk: {source: walk.anim}\nnodes:\n"
            "  p: &base {type: clip, clip: walk}\n  q:\n    <<: *base\n    rate: 2\noutput: q\n")
    diag = single(read_file(tmp_path, "merge.yaml", text), "missing-key")
    assert (diag.line, diag.column) == (7, 5) and "merge key" in diag.hint
    text = ("graphrt: 1\nclips:\n  walk: &c {source: walk.anim}\n  run: {<<: *c, source: run.anim}\n"
            "nodes:\n  p: {type: clip, clip: run}\noutput: p\n")
    diag = single(read_file(tmp_path, "merge2.yaml", text), "unknown-key")
    assert (diag.line, diag.column) == (4, 9) and "merge key" in diag.hint
    text = text.replace(", source: run.anim", "")
    result = read_file(tmp_path, "merge3.yaml", text)
    assert [(d.code, "merge key" in (d.hint or "")) for d in result.diagnostics] == [
        ("missing-key", True), ("unknown-key", True)]


def test_wrong_types_everywhere(tmp_path):
    text = """\
graphrt: 1
name: [x]
rig: 5
clips: {walk: {source: 1, animation: [0], range: a, velocity: fast, markers: {m: x}, root_motion: yes}}
parameters: {speed: {type: number, default: [], min: a}}
events: JUMP
masks: {upper: 3}
nodes:
  p: {type: clip, clip: [walk], rate: {}, paused: [], start: x, end: 1, event: 2, sync: 3}
  d: {type: dissolve, a: 1, b: 2, t: [], sync: maybe}
  b: {type: blendspace, samples: {at: 1}, x: {}}
output: 7
graphs: [1]
machines: {m: {initial: 1, states: [], transitions: {}}}
mover: {speed: [], gravity: down, walls: 5}
"""
    result = read_file(tmp_path, "types.yaml", text)
    assert result.document is None
    lines = text.splitlines()
    assert len(result.diagnostics) >= 30
    for diag in result.diagnostics:
        assert diag.code in ("wrong-type", "bad-value"), diag.format()
        assert diag.line >= 2 and diag.column >= 1, diag.format()
        assert lines[diag.line - 1][diag.column - 1:] != "", diag.format()
    flagged = {d.line for d in result.diagnostics}
    assert flagged == set(range(2, 16)) - {8}     # line 8 is `nodes:`


def test_wrong_version(tmp_path):
    diag = single(read_file(tmp_path, "v2.yaml", GOOD.replace("graphrt: 1", "graphrt: 2")),
                  "unsupported-version")
    assert (diag.line, diag.column) == (1, 10)


@pytest.mark.parametrize("content", ["", "\n\n", "# only a comment\n", "   \n# x\n", "~\n", "null\n", "---\n"])
def test_empty_file(tmp_path, content):
    single(read_file(tmp_path, "empty.yaml", content), "empty-document")


def test_empty_json(tmp_path):
    single(read_file(tmp_path, "empty.json", "  \n"), "empty-document")


@pytest.mark.parametrize("content, word", [("- a\n- b\n", "a list"), ("42\n", "the number 42"),
                                           ('"text"\n', "the string 'text'")])
def test_not_a_mapping(tmp_path, content, word):
    diag = single(read_file(tmp_path, "list.yaml", content), "not-a-mapping")
    assert word in diag.message


def test_unreadable_paths(tmp_path):
    diag = single(read_document(tmp_path / "missing.yaml"), "unreadable-file")
    assert "no such file" in diag.message
    single(read_document(tmp_path), "unreadable-file")


def test_limits_on_values_strings_and_graph_size(tmp_path):
    many = "graphrt: 1\nnodes:\n" + "".join(f"  n{i}: {{type: pose, rest: true}}\n" for i in range(30)) + "output: n0\n"
    diag = single(read_file(tmp_path, "many.yaml", many, limits=Limits(max_graph_nodes=20)), "too-many-nodes")
    assert "30 nodes" in diag.message
    single(read_file(tmp_path, "values.yaml", many, limits=Limits(max_values=50)), "too-many-values")
    for text in ("name: " + "x" * 100, "name: '" + "x" * 100 + "'", "k" * 100 + ": 1"):
        diag = single(read_file(tmp_path, "long.yaml", f"graphrt: 1\n{text}\n",
                                limits=Limits(max_string=50)), "too-long-string")
        assert diag.line == 2
    single(read_file(tmp_path, "long.json", '{"graphrt": 1, "name": "' + "x" * 100 + '"}',
                     limits=Limits(max_string=50)), "too-long-string")


def test_huge_integers(tmp_path):
    single(read_file(tmp_path, "int.yaml", "graphrt: 1\nx: " + "9" * 6000 + "\n"), "bad-number")
    single(read_file(tmp_path, "int.json", '{"x": ' + "9" * 6000 + "}"), "bad-number")


def test_multiple_documents(tmp_path):
    single(read_file(tmp_path, "two.yaml", GOOD + "---\n" + GOOD), "multiple-documents")


def test_refused_python_tags(tmp_path):
    single(read_file(tmp_path, "evil.yaml", "graphrt: 1\nname: !!python/object/apply:os.system [touch pwned]\n"),
           "unknown-tag")
    assert not (tmp_path / "pwned").exists()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_mutated_documents_never_raise(data):
    text = GOOD
    for _ in range(data.draw(st.integers(1, 4))):
        at = data.draw(st.integers(0, len(text)))
        action = data.draw(st.sampled_from(["insert", "delete", "swap"]))
        if action == "insert":
            text = text[:at] + data.draw(st.sampled_from(list("{}[]:,-&*!|>'\"#\t \n%@`") + ["on", "yes", "\x00"])) + text[at:]
        elif action == "delete":
            text = text[:at] + text[at + data.draw(st.integers(1, 5)):]
        else:
            text = text[:at] + text[at:][::-1][:3] + text[at + 3:]
    result = read_document(text, filename="m.yaml")
    assert result.ok or result.diagnostics
    for diag in result.diagnostics:
        assert diag.code and diag.message


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_never_raise(raw):
    for name in ("r.yaml", "r.json"):
        result = read_document(raw, filename=name)
        assert result.diagnostics and not result.ok or result.ok
