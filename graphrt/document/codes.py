"""Catalogue of the diagnostic codes the document reader and the expression checker emit.

Codes are stable: scripts and editors match on them. Each entry gives the severity, a
one-line summary and an example message. The validator (`graphrt.compile.codes`) keeps
the catalogue of semantic codes; `graphrt validate --list-codes` prints both.
"""
from __future__ import annotations

from typing import NamedTuple

from ..diagnostics import Severity


class CodeInfo(NamedTuple):
    severity: Severity
    summary: str
    example: str
    fix: str = ""


E, W = Severity.ERROR, Severity.WARNING

CODES: dict[str, CodeInfo] = {
    # -- reading the file ----------------------------------------------------------------
    "unreadable-file": CodeInfo(E, "the document file does not exist or cannot be read",
                                "graphs/jump.yaml: error[unreadable-file]: no such file",
        fix="check the path (relative to the working directory) and the file's permissions"),
    "too-large": CodeInfo(E, "the file is larger than the reader's size limit (checked before reading)",
                          "big.yaml: error[too-large]: the document is 52,428,800 bytes; the limit is 4,194,304",
        fix='split the graph into several documents, or raise Limits.max_bytes'),
    "binary-file": CodeInfo(E, "the file holds binary data (NUL bytes), not text",
                            "x.yaml:@12: error[binary-file]: binary data (a NUL byte) at byte 12",
        fix='pass the YAML or JSON document, not a binary asset'),
    "invalid-utf8": CodeInfo(E, "the file is not valid UTF-8 text",
                             "x.yaml:3:7: error[invalid-utf8]: byte 0xff at byte 41 is not valid UTF-8",
        fix='save the file as UTF-8'),
    "empty-document": CodeInfo(E, "the file holds no document (empty, only comments, or null)",
                               "x.yaml: error[empty-document]: the file holds no document",
        fix='start the document with `graphrt: 1`'),
    "multiple-documents": CodeInfo(E, "a YAML stream with more than one document (---)",
                                   "x.yaml:9:1: error[multiple-documents]: a second document starts here",
        fix='keep one document per file (remove the second ---)'),
    "not-a-mapping": CodeInfo(E, "the document (root) is not a mapping of keys",
                              "x.yaml:1:1: error[not-a-mapping]: the document is a list; expected a mapping",
        fix='write the document as keys: graphrt, nodes, output, …'),
    # -- syntax --------------------------------------------------------------------------
    "yaml-syntax": CodeInfo(E, "malformed YAML",
                            "x.yaml:4:9: error[yaml-syntax]: mapping values are not allowed here",
        fix='fix the YAML at the position shown (indent with spaces, close brackets and quotes)'),
    "json-syntax": CodeInfo(E, "malformed JSON (strict: no comments, trailing commas or NaN)",
                            "x.json:2:17: error[json-syntax]: expected ',' or '}'",
        fix='fix the JSON at the position shown'),
    "duplicate-key": CodeInfo(E, "a key appears twice in one mapping",
                              "x.yaml:7:3: error[duplicate-key]: duplicate key 'walk' (first at line 5)",
        fix='remove or rename one of the two keys'),
    "complex-key": CodeInfo(E, "a mapping key that is a mapping or a sequence",
                            "x.yaml:3:3: error[complex-key]: keys must be plain strings",
        fix='use a plain string as the key'),
    "unknown-tag": CodeInfo(E, "an explicit YAML tag other than the core schema's (!!str, !!int, …)",
                            "x.yaml:2:7: error[unknown-tag]: tag '!!python/object' is not allowed",
        fix='remove the tag; write the value plainly'),
    "undefined-alias": CodeInfo(E, "an alias (*name) with no anchor (&name) before it",
                                "x.yaml:5:9: error[undefined-alias]: no anchor '&walk' before this alias",
        fix='define the anchor (&name) before the alias (*name)'),
    "recursive-alias": CodeInfo(E, "an alias used inside the value it refers to",
                                "x.yaml:2:5: error[recursive-alias]: alias '*a' is inside its own anchor",
        fix='do not refer to a value from inside itself'),
    # -- limits --------------------------------------------------------------------------
    "too-deep": CodeInfo(E, "nesting deeper than the depth limit",
                         "x.yaml:65:3: error[too-deep]: nesting deeper than 64 levels",
        fix='flatten the document (graph documents need fewer than 10 levels)'),
    "too-many-values": CodeInfo(E, "more values than the limit (aliases counted expanded)",
                                "x.yaml:9:5: error[too-many-values]: more than 500,000 values",
        fix='split the document, or raise Limits.max_values'),
    "too-many-aliases": CodeInfo(E, "more alias uses than the limit (alias bomb)",
                                 "x.yaml:12:8: error[too-many-aliases]: more than 1,000 aliases",
        fix='write the values out, or use fewer aliases'),
    "alias-bomb": CodeInfo(E, "aliases that would expand past the value limit (billion laughs)",
                           "x.yaml:9:8: error[alias-bomb]: aliases expand to more than 500,000 values",
        fix='do not nest aliases of aliases'),
    "too-long-string": CodeInfo(E, "a string or key longer than the limit",
                                "x.yaml:3:9: error[too-long-string]: a string of 70,000 characters; the limit is 65,536",
        fix='shorten the string'),
    "too-many-nodes": CodeInfo(E, "more graph nodes and states than the limit",
                               "x.yaml:1:1: error[too-many-nodes]: 25,000 nodes and states; the limit is 20,000",
        fix='split the graph into several documents, or raise Limits.max_graph_nodes'),
    "bad-number": CodeInfo(E, "a number too large to read",
                           "x.yaml:3:9: error[bad-number]: an integer with 5,000 digits",
        fix='write a smaller number'),
    # -- the models ----------------------------------------------------------------------
    "unsupported-version": CodeInfo(E, "`graphrt:` is not a format version this graphrt reads",
                                    "x.yaml:1:10: error[unsupported-version]: format version 2; this graphrt reads version 1",
        fix='write `graphrt: 1`'),
    "unknown-key": CodeInfo(E, "a key the format does not have here",
                            "x.yaml:6:24: error[unknown-key]: unknown key 'rat' in clip node (did you mean 'rate'?)",
        fix='fix the spelling (see the hint) or remove the key; docs/format.md lists every key'),
    "missing-key": CodeInfo(E, "a required key is missing",
                            "x.yaml:6:11: error[missing-key]: missing key 'clip' in clip node",
        fix='add the key'),
    "wrong-type": CodeInfo(E, "a value of the wrong type (e.g. a string where a number goes)",
                           "x.yaml:8:31: error[wrong-type]: expected a number, got the string 'fast'",
        fix='give a value of the expected type (quotes make a string; true/false a boolean)'),
    "bad-value": CodeInfo(E, "a value of the right type but not allowed (choice, range, length, pattern)",
                          "x.yaml:6:40: error[bad-value]: expected one of loop, hold, stop, event; got 'lop' (did you mean 'loop'?)",
        fix='use one of the allowed values (see the hint)'),
    "unknown-node-type": CodeInfo(E, "a node `type` that is not one of the format's node types",
                                  "x.yaml:9:14: error[unknown-node-type]: unknown node type 'disolve' (did you mean 'dissolve'?)",
        fix='use one of the node types in docs/format.md'),
    "conflicting-keys": CodeInfo(E, "keys that exclude each other given together",
                                 "x.yaml:12:7: error[conflicting-keys]: give one of `clip`, `graph`, `machine`, not `clip` and `graph`",
        fix='keep only one of the keys'),
    # -- expressions ---------------------------------------------------------------------
    "expr-syntax": CodeInfo(E, "an expression that does not parse",
                            "x.yaml:9:45: error[expr-syntax]: expected ')' to close '(' at column 7",
        fix='fix the expression at the column shown (docs/expressions.md)'),
    "expr-too-long": CodeInfo(E, "an expression longer or deeper than the limits",
                              "x.yaml:9:40: error[expr-too-long]: expression nested deeper than 64",
        fix='split the computation, or simplify the expression'),
    "unknown-name": CodeInfo(E, "an expression names no parameter (or a machine-only name outside a machine)",
                             "x.yaml:9:46: error[unknown-name]: unknown name 'sped' (did you mean 'speed'?)",
        fix='declare the parameter under `parameters:` or fix the spelling'),
    "unknown-function": CodeInfo(E, "an expression calls a function the language does not have",
                                 "x.yaml:9:40: error[unknown-function]: unknown function 'clip' (did you mean 'clamp'?)",
        fix='use clamp, min, max, abs, lerp or smoothstep'),
    "expr-arity": CodeInfo(E, "a function called with the wrong number of arguments",
                           "x.yaml:9:40: error[expr-arity]: clamp takes 3 arguments (x, lo, hi), got 2",
        fix='pass the arguments the function takes'),
    "expr-type": CodeInfo(E, "an expression mixing numbers and booleans, or of the wrong type for its key",
                          "x.yaml:9:40: error[expr-type]: `when` needs a boolean; this expression is a number",
        fix='compare numbers to get a boolean (`speed > 0`); do not do arithmetic on booleans'),
}
"""Code -> (severity, summary, example) for every code of the reader and expression checker."""


def code_info(code: str) -> CodeInfo | None:
    return CODES.get(code)
