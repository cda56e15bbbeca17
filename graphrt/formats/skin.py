"""CSE169 `.skin` meshes → `Skin`.

Sections (each `NAME COUNT { rows }`, any order, each at most once):

    positions V { x y z  ×V }
    normals V { x y z  ×V }                     # optional; computed from triangles if absent
    skinweights V { n  j1 w1 … jn wn  ×V }       # per vertex: influence count, then joint/weight pairs
    triangles F { a b c  ×F }                   # vertex indices, counter-clockwise
    bindings J { matrix { ax ay az  bx by bz  cx cy cz  dx dy dz }  ×J }

A binding `matrix` has 4 rows of 3 numbers: the joint's world x axis (a), y axis (b),
z axis (c) and position (d) at bind time, i.e. the *columns* of the 4×4 world matrix
(CSE169's Matrix34 layout):

    B = | ax bx cx dx |
        | ay by cy dy |
        | az bz cz dz |
        |  0  0  0  1 |

Checked on the wasp: the d rows of wasp.skin are the joint positions of wasp.skel's
forward kinematics with the root at (0, 0.95, −0.15) and every angle 0 (the bind pose;
the `.skel` rest pose is not the bind pose). All rotations in the shared files are
identity, so the axes-as-columns reading rests on the Matrix34 layout.

Joint indices in `skinweights` are joint indices of the skeleton in file order and must
be < the number of bindings. Each vertex's weights are normalised to sum to 1 (the course
files round them to 5–6 decimals, so their sums are off by up to 1e-6); with every world
matrix equal to its bind matrix, skinning then gives back the file's positions. `Skin.joints`/`weights` are (V, K) with K the largest
influence count, padded with joint 0 and weight 0.
"""
from __future__ import annotations

import os

import numpy as np

from ..skinning import Skin
from .tokens import TokenReader, read_text

__all__ = ["load_skin", "parse_skin", "describe"]

_SECTIONS = ("positions", "normals", "skinweights", "triangles", "bindings")
_REQUIRED = ("positions", "skinweights", "triangles", "bindings")


def parse_skin(text: str, file: str | None = None) -> Skin:
    """Read a `.skin` text into a `Skin`; raises FormatError (codes ``skin-*``)."""
    reader = TokenReader(text, file, "skin")
    found: dict[str, object] = {}
    where: dict[str, int] = {}
    while not reader.at_end():
        index = reader.pos
        name = reader.word("a section name (" + ", ".join(_SECTIONS) + ")")
        if name not in _SECTIONS:
            raise reader.error(f"unknown section '{name}'", index=index, hint="expected one of " + ", ".join(_SECTIONS))
        if name in found:
            raise reader.error(f"section '{name}' given twice", code="skin-duplicate", index=index)
        where[name] = index
        count = reader.integer(f"the row count after '{name}'")
        reader.expect("{", f"after '{name} {count}'")
        found[name] = _SECTION_READERS[name](reader, count)
    if not found:
        raise reader.error("the file has no sections", code="skin-missing",
                           hint="expected positions, skinweights, triangles and bindings")
    for name in _REQUIRED:
        if name not in found:
            raise reader.error(f"the skin has no '{name}' section", code="skin-missing", index=0)
    positions = found["positions"]
    vertices = positions.shape[0]
    joints, weights = found["skinweights"]
    triangles = found["triangles"]
    bindings = found["bindings"]
    normals = found.get("normals")
    for name, rows in (("normals", normals), ("skinweights", joints)):
        if rows is not None and rows.shape[0] != vertices:
            raise reader.error(f"'{name}' has {rows.shape[0]} rows but 'positions' has {vertices}",
                               code="skin-count", index=where[name])
    if triangles.size and triangles.max() >= vertices:
        raise reader.error(f"a triangle uses vertex {int(triangles.max())} but there are only {vertices} vertices",
                           code="skin-index", index=where["triangles"])
    if joints.size and joints.max() >= bindings.shape[0]:
        raise reader.error(f"a skin weight names joint {int(joints.max())} but there are only "
                           f"{bindings.shape[0]} bindings", code="skin-index", index=where["skinweights"])
    if normals is None:
        normals = vertex_normals(positions, triangles)
    return Skin(positions=positions, normals=normals, joints=joints, weights=weights,
                triangles=triangles, bind_matrices=bindings, source=file)


def _read_vectors(reader: TokenReader, count: int, name: str) -> np.ndarray:
    rows = reader.number_rows(count, 3, "row", name)
    reader.close_counted(name, count, "row")
    return rows


def _read_triangles(reader: TokenReader, count: int) -> np.ndarray:
    tris = np.empty((reader.room(count, 3), 3), dtype=np.intp)
    for r in range(count):
        for c in range(3):
            if reader.peek() == "}":
                raise reader.error(f"'triangles' declares {count} triangles but the block closes after {r}",
                                   code="skin-count")
            tris[r, c] = reader.integer(f"vertex {c + 1} of triangle {r}")
    reader.close_counted("triangles", count, "triangle")
    return tris


def _read_weights(reader: TokenReader, count: int) -> tuple[np.ndarray, np.ndarray]:
    rows: list[list[tuple[int, float]]] = []
    for r in range(count):
        if reader.peek() == "}":
            raise reader.error(f"'skinweights' declares {count} vertices but the block closes after {r}",
                               code="skin-count")
        n = reader.integer(f"the influence count of vertex {r}")
        pairs = []
        for k in range(n):
            if reader.peek() == "}":
                raise reader.error(f"vertex {r} declares {n} influences but the block closes after {k}",
                                   code="skin-count")
            j = reader.integer(f"joint {k + 1} of vertex {r}")
            w_at = reader.pos
            w = reader.number(f"weight {k + 1} of vertex {r}")
            if w < 0.0:
                raise reader.error(f"vertex {r} has a negative weight {w:g}", code="skin-weight", index=w_at)
            pairs.append((j, w))
        if n == 0 or sum(w for _, w in pairs) <= 0.0:
            raise reader.error(f"vertex {r} has no weight (its weights sum to 0)", code="skin-weight",
                               index=reader.pos - 1)
        rows.append(pairs)
    reader.close_counted("skinweights", count, "vertex")
    k = max((len(p) for p in rows), default=1)
    joints = np.zeros((count, k), dtype=np.intp)
    weights = np.zeros((count, k), dtype=np.float64)
    for r, pairs in enumerate(rows):
        for i, (j, w) in enumerate(pairs):
            joints[r, i] = j
            weights[r, i] = w
    weights /= weights.sum(axis=1, keepdims=True)
    return joints, weights


def _read_bindings(reader: TokenReader, count: int) -> np.ndarray:
    out = np.zeros((reader.room(count, 15), 4, 4))
    for b in range(count):
        at = reader.pos
        token = reader.next(f"'matrix' (binding {b} of {count})")
        if token == "}":
            raise reader.error(f"'bindings' declares {count} matrices but the block closes after {b}",
                               code="skin-count", index=at)
        if token != "matrix":
            raise reader.error(f"expected 'matrix' for binding {b}, found '{token}'", index=at)
        reader.expect("{", f"after 'matrix' (binding {b})")
        rows = reader.number_rows(4, 3, "row", f"matrix {b}")
        reader.close_counted(f"matrix {b}", 4, "row")
        out[b, :3, :] = rows.T          # rows a, b, c, d are the columns of the world matrix
        out[b, 3, 3] = 1.0
    reader.close_counted("bindings", count, "matrix")
    return out


_SECTION_READERS = {
    "positions": lambda r, n: _read_vectors(r, n, "positions"),
    "normals": lambda r, n: _read_vectors(r, n, "normals"),
    "skinweights": _read_weights,
    "triangles": _read_triangles,
    "bindings": _read_bindings,
}


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (for skins that give none)."""
    normals = np.zeros_like(positions)
    if triangles.size:
        p = positions[triangles]
        face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        for c in range(3):
            np.add.at(normals, triangles[:, c], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return normals / np.where(length > 0, length, 1.0)


def load_skin(path: str | os.PathLike) -> Skin:
    """Read a CSE169 `.skin` file. Raises FormatError (codes ``skin-*``) on a bad file."""
    file = str(path)
    return parse_skin(read_text(path, "skin"), file)


def describe(path: str | os.PathLike) -> str:
    """A readable summary of a `.skin` file for `graphrt inspect`."""
    skin = load_skin(path)
    influences = (skin.weights > 0).sum(axis=1)
    sums = skin.weights.sum(axis=1)
    lo, hi = skin.positions.min(axis=0), skin.positions.max(axis=0)
    used = np.unique(skin.joints[skin.weights > 0])
    return "\n".join([
        f"{skin.source}: CSE169 skin",
        f"  vertices: {skin.positions.shape[0]}, triangles: {skin.triangles.shape[0]}, "
        f"bindings: {skin.bind_matrices.shape[0]}",
        f"  influences per vertex: {influences.min()} .. {influences.max()} "
        f"({int(influences.sum())} in all); weight sums {sums.min():.6g} .. {sums.max():.6g}",
        f"  joints used: {used.size} ({', '.join(str(j) for j in used[:24])}{' …' if used.size > 24 else ''})",
        "  bounds: (" + " ".join(f"{v:g}" for v in lo) + ") .. (" + " ".join(f"{v:g}" for v in hi) + ")",
    ])
