"""The JSON Schema of the document format, generated from the pydantic models.

`schemas/graph.schema.json` in the repository is this function's output (`graphrt schema
-o schemas/graph.schema.json`); tests/test_schema.py fails when the committed copy is
stale. Editors use it through the modeline
``# yaml-language-server: $schema=../schemas/graph.schema.json`` (docs/format.md).
"""
from __future__ import annotations

import json
from typing import Any

from .models import FORMAT_VERSION, GraphDocument

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_ID = f"urn:graphrt:graph-document:{FORMAT_VERSION}"


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a graph document, as a dict."""
    body = GraphDocument.model_json_schema(by_alias=True, mode="validation")
    head = {
        "$schema": SCHEMA_DIALECT,
        "$id": SCHEMA_ID,
        "title": f"graphrt graph document, format version {FORMAT_VERSION}",
    }
    body.pop("title", None)
    return {**head, **body}


def schema_text() -> str:
    """The schema as the committed file holds it: indented JSON, keys in model order."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"
