"""The committed JSON Schema: fresh, described, valid, and agreeing with graphs/."""
from __future__ import annotations

import json
import os
from pathlib import Path

import jsonschema
import pytest

from graphrt.cli.main import main as cli
from graphrt.document.reader import read_document
from graphrt.document.schema import json_schema, schema_text

PROJECT = Path(__file__).resolve().parent.parent
SCHEMA_FILE = PROJECT / "schemas" / "graph.schema.json"
GRAPHS = PROJECT / "graphs"


def committed() -> dict:
    return json.loads(SCHEMA_FILE.read_text(encoding="utf-8"))


def test_committed_schema_is_fresh():
    assert committed() == json_schema(), (
        "schemas/graph.schema.json is stale: run `graphrt schema -o schemas/graph.schema.json`")
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text()


def test_schema_is_valid_draft_2020_12():
    schema = committed()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"] and schema["title"]
    jsonschema.Draft202012Validator.check_schema(schema)


def _walk(node, where=""):
    if isinstance(node, dict):
        yield where, node
        for key, value in node.items():
            yield from _walk(value, f"{where}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _walk(value, f"{where}/{i}")


def test_every_field_and_model_has_a_description():
    schema = committed()
    missing = []
    for where, node in _walk(schema):
        for name, prop in (node.get("properties") or {}).items():
            if not isinstance(prop, dict) or not prop.get("description"):
                missing.append(f"{where}/properties/{name}")
    for name, definition in schema["$defs"].items():
        if not definition.get("description"):
            missing.append(f"$defs/{name}")
    assert not missing, missing
    assert schema.get("description")
    assert len(schema["$defs"]) >= 30


def test_node_types_are_a_discriminated_one_of():
    schema = committed()
    nodes = schema["properties"]["nodes"]["additionalProperties"]["oneOf"]
    consts = sorted(schema["$defs"][ref["$ref"].split("/")[-1]]["properties"]["type"]["const"]
                    for ref in nodes)
    from graphrt.document.models import NODE_TYPES
    assert consts == sorted(NODE_TYPES)


def graph_files() -> list[Path]:
    if not GRAPHS.is_dir():
        return []
    return sorted(p for p in GRAPHS.rglob("*") if p.suffix in (".yaml", ".yml", ".json"))


def test_graphs_validate_against_the_schema():
    """Every YAML/JSON file under graphs/ (none yet is fine) validates with `jsonschema`."""
    validator = jsonschema.Draft202012Validator(committed())
    problems = []
    for path in graph_files():
        result = read_document(path)
        if result.data is None:
            problems.append(f"{path}: {[d.format() for d in result.diagnostics]}")
            continue
        for error in validator.iter_errors(result.data):
            problems.append(f"{path.relative_to(PROJECT)}: {'/'.join(map(str, error.path))}: {error.message[:200]}")
    assert not problems, "\n".join(problems)


def test_graph_yaml_files_start_with_the_modeline():
    bad = []
    for path in graph_files():
        if path.suffix == ".json":
            continue
        relative = os.path.relpath(SCHEMA_FILE, path.parent).replace(os.sep, "/")
        first = path.read_text(encoding="utf-8").splitlines()[:1]
        if first != [f"# yaml-language-server: $schema={relative}"]:
            bad.append(f"{path.relative_to(PROJECT)}: first line {first!r}, expected "
                       f"'# yaml-language-server: $schema={relative}'")
    assert not bad, "\n".join(bad)


def test_schema_and_models_agree_on_examples():
    validator = jsonschema.Draft202012Validator(committed())
    good = {"graphrt": 1, "nodes": {"n": {"type": "dissolve", "a": "x", "b": "y", "t": "speed / 2"}},
            "output": "n", "machines": {"m": {"initial": "a", "states": {"a": {"clip": "c"}},
                                              "transitions": [{"from": "*", "on": "GO", "to": "a"}]}},
            "rig": {"joints": {"root": {"channels": ["tx", "rz"]}}}}
    assert list(validator.iter_errors(good)) == []
    assert read_document(json.dumps(good), filename="g.json").ok
    for bad in [{**good, "extra": 1}, {**good, "graphrt": 2},
                {**good, "nodes": {"n": {"type": "dissolve", "a": "x", "b": "y"}}},
                {**good, "nodes": {"n": {"type": "clip", "clip": "c", "end": "lop"}}},
                {**good, "rig": {"joints": {"root": {"channels": ["qx"]}}}}]:
        assert list(validator.iter_errors(bad)), bad
        assert not read_document(json.dumps(bad), filename="g.json").ok, bad


def test_cli_writes_the_schema(tmp_path, capsys):
    assert cli(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == json_schema()
    out = tmp_path / "s.json"
    assert cli(["schema", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == schema_text()
    # a missing folder is made (as `graphrt run --out` does; review R6 D2) ...
    deep = tmp_path / "no" / "such" / "dir.json"
    assert cli(["schema", "-o", str(deep)]) == 0 and deep.read_text(encoding="utf-8") == schema_text()
    # ... a path through a file cannot be
    assert cli(["schema", "-o", str(out / "x.json")]) == 1
    assert "graphrt schema: cannot write" in capsys.readouterr().err
