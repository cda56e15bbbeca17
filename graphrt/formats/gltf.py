"""glTF 2.0 (`.gltf` + embedded or external buffers, `.glb`): rigs, clips and skins.

Read with plain `json` + numpy rather than pygltflib: animation needs a small part of
glTF (accessors, nodes, skins, animations, one mesh), the reader is a few hundred lines
with no extra dependency, and owning it gives full control over error reporting (every
problem names the file and the JSON path or GLB byte offset, and what was expected).
Images, textures and materials are never decoded (GLB image views and data-URI images
are skipped); morph-target `weights` channels are ignored.

Mapping (see docs/poses-rigs-clips.md, "BVH and glTF"):
- joints: the first skin's joints, in skin order (so `JOINTS_0` indices are rig joint
  indices). A file without a skin uses the animated nodes and their ancestors (all
  nodes if nothing is animated), parents first. A joint's name is the node's name, or
  ``node<i>`` for an unnamed node; a name used by several joints becomes ``<name>_<i>``.
- parent: the nearest ancestor that is a joint. The transforms of non-joint nodes
  between a joint and its parent joint (for a root joint, all its non-joint ancestors,
  e.g. CesiumMan's Z-up→Y-up matrix node) are *folded* into the joint: into its rest
  translation, rotation and scale, and into its animation keys, so that forward
  kinematics gives glTF's world matrices and the skin's inverse bind matrices fit. The
  fold is exact for rigid or uniformly scaled ancestors (nearly all files).
- channels per joint: translation floats ``J.tx|ty|tz`` (rest = node translation), one
  quaternion slot ``J`` (rest = node rotation), scale floats ``J.sx|sy|sz`` (kind scale,
  rest = node scale). A node given by `matrix` is decomposed into TRS.
- clips: ``animation=`` a name, ``animation<i>`` or an index (the first by default);
  duration from 0 to the largest key time; ``wrap = "cycle"``. Translation and scale
  samplers become three FloatTracks each, rotation a QuatTrack, with their LINEAR, STEP
  or CUBICSPLINE interpolation (tangents converted to per-second slopes as stored).
  Rotation keys are normalised (files store e.g. 0.383/0.924, norm 1.00023); channels
  on nodes that are not joints are dropped.
- skins (`load_skin`): the first node with a mesh and a skin; all its triangle
  primitives concatenated; bind matrices = inverses of `inverseBindMatrices` (identity
  when absent); normals from `NORMAL`, else area-weighted face normals; weights
  normalised per vertex (CesiumMan stores sums down to 0.18, as three.js also fixes).
- `scale=` multiplies every translation (rest, keys, skin positions, bind matrices).

Error codes (`FormatError`, with `Diagnostic.path` = JSON path, `offset` = GLB byte):
``gltf-io`` unreadable file, ``glb-header`` bad magic/version/length, ``glb-chunk`` bad
chunk lengths or types, ``gltf-json`` invalid JSON or a missing/mistyped field or
reference, ``gltf-version`` not glTF 2.x, ``gltf-buffer`` missing/short/undecodable
buffer or a URI outside the file's folder, ``gltf-accessor`` out-of-range view or
accessor, bad component type, NaN/inf, ``gltf-animation`` unknown interpolation, key
times not increasing, wrong output count, no channels, ``gltf-skin`` no skinned mesh or
bad joint indices, ``gltf-option`` no such animation, ``gltf-extension`` a required
compression extension (meshopt, Draco for skins) that is not read.
"""
from __future__ import annotations

import base64
import binascii
import json
import re
import struct
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence
from urllib.parse import unquote, unquote_to_bytes

import numpy as np

from .. import quat as Q
from ..clip import Clip, FloatTrack, Interpolation, QuatTrack
from ..diagnostics import Diagnostic, FormatError
from ..rig import FloatChannel, FloatKind, Joint, MirrorMode, QuatSlot, Rig
from ..skinning import Skin

__all__ = ["load_rig", "load_clip", "load_skin", "describe", "GltfFile", "animation_names"]

_GLB_MAGIC = b"glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942
_COMPONENTS = {5120: np.dtype("i1"), 5121: np.dtype("u1"), 5122: np.dtype("<i2"),
               5123: np.dtype("<u2"), 5125: np.dtype("<u4"), 5126: np.dtype("<f4")}
_NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_INTERPOLATION = {"LINEAR": Interpolation.LINEAR, "STEP": Interpolation.STEP,
                  "CUBICSPLINE": Interpolation.CUBICSPLINE}
_PATHS = ("translation", "rotation", "scale")
_OPTIONS = ("scale", "animation")
_MISSING = object()


# ---------------------------------------------------------------------------------------
# The parsed file
# ---------------------------------------------------------------------------------------
def _where(path: tuple) -> str:
    return Diagnostic("", "", path=tuple(path)).path_str()


class GltfFile:
    """A glTF document with its binary data, read lazily and checked on access.

    Every accessor returns numpy arrays; every problem raises `FormatError` with the file
    and the JSON path (or GLB byte offset) of the offending field.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.file = str(path)
        self.glb_bin: bytes | None = None
        self.glb_chunks: list[tuple[str, int]] = []
        self._buffers: dict[int, bytes] = {}
        self._parents: list[int] | None = None
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            raise self.error("gltf-io", f"cannot read the file: {exc.strerror or exc}") from None
        self.json = self._parse(data)
        root = self.obj(self.json, ())
        asset = self.field(root, "asset", (), dict)
        version = self.field(asset, "version", ("asset",), str)
        if not re.match(r"2(\.|$)", version):
            raise self.error("gltf-version", f"asset.version is {version!r}: only glTF 2.x is supported",
                             path=("asset", "version"))
        self.root = root
        self._check_extensions(("EXT_meshopt_compression",))

    def _check_extensions(self, unsupported: Sequence[str]) -> None:
        """A required extension that changes how buffers are read cannot be ignored."""
        for k, name in enumerate(self.field(self.root, "extensionsRequired", (), list, [])):
            if name in unsupported:
                raise self.error("gltf-extension", f"the file requires {name}, which graphrt does not read",
                                 ("extensionsRequired", k), hint="re-export without compression")

    # -- errors and typed access ---------------------------------------------------------
    def error(self, code: str, message: str, path: tuple = (), offset: int | None = None,
              hint: str | None = None, line: int = 0, column: int = 0) -> FormatError:
        if path:
            message = f"{_where(path)}: {message}"
        return FormatError(Diagnostic(code=code, message=message, file=self.file, path=tuple(path),
                                      offset=offset, hint=hint, line=line, column=column))

    def obj(self, value: Any, path: tuple) -> dict:
        if not isinstance(value, dict):
            raise self.error("gltf-json", f"expected an object, found {type(value).__name__}", path)
        return value

    def field(self, obj: dict, key: str, path: tuple, kind: type | tuple, default: Any = _MISSING) -> Any:
        """`obj[key]` checked against `kind` (int excludes bool; float accepts int)."""
        if key not in obj:
            if default is _MISSING:
                raise self.error("gltf-json", f"missing required field {key!r}", path)
            return default
        value = obj[key]
        t = type(value)
        if t is kind or (kind is float and t is int):     # the common, exact cases first
            return value
        kinds = kind if isinstance(kind, tuple) else (kind,)
        ok = any((isinstance(value, int) and not isinstance(value, bool)) if k is int else
                 (isinstance(value, (int, float)) and not isinstance(value, bool)) if k is float else
                 isinstance(value, k) for k in kinds)
        if not ok:
            names = " or ".join({int: "an integer", float: "a number", str: "a string", list: "an array",
                                 dict: "an object", bool: "a boolean"}.get(k, k.__name__) for k in kinds)
            raise self.error("gltf-json", f"expected {names}, found {json.dumps(value)[:40]}", path + (key,))
        return value

    def items(self, key: str) -> list:
        value = self.field(self.root, key, (), list, [])
        return value

    def ref(self, obj: dict, key: str, path: tuple, collection: str, default: Any = _MISSING) -> int:
        """An index field that must point into the top-level array `collection`."""
        index = self.field(obj, key, path, int, default)
        if index is None or index is default:
            return index
        size = len(self.items(collection))
        if not 0 <= index < size:
            raise self.error("gltf-json", f"refers to {collection}[{index}], but the file has {size}",
                             path + (key,))
        return index

    def numbers(self, obj: dict, key: str, path: tuple, length: int, default: Sequence[float]) -> np.ndarray:
        value = self.field(obj, key, path, list, None)
        if value is None:
            return np.asarray(default, dtype=np.float64)
        if len(value) != length or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise self.error("gltf-json", f"expected {length} numbers", path + (key,))
        array = np.asarray(value, dtype=np.float64)
        if not np.all(np.isfinite(array)):
            raise self.error("gltf-json", "values must be finite", path + (key,))
        return array

    # -- container ------------------------------------------------------------------------
    def _parse(self, data: bytes) -> Any:
        if data[:4] == _GLB_MAGIC or self.path.suffix.lower() == ".glb":
            return self._parse_glb(data)
        return self._parse_json_text(data, base_offset=None)

    def _parse_json_text(self, data: bytes, base_offset: int | None) -> Any:
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise self.error("gltf-json", f"the JSON is not UTF-8 text (byte {exc.start})",
                             offset=(base_offset or 0) + exc.start) from None
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            if base_offset is None:
                raise self.error("gltf-json", f"invalid JSON: {exc.msg}", line=exc.lineno, column=exc.colno,
                                 hint="the file may be truncated" if exc.pos >= len(text) - 1 else None) from None
            raise self.error("gltf-json", f"invalid JSON in the GLB JSON chunk: {exc.msg}",
                             offset=base_offset + len(text[:exc.pos].encode("utf-8"))) from None

    def _parse_glb(self, data: bytes) -> Any:
        if len(data) < 12:
            raise self.error("glb-header", f"a GLB file starts with a 12-byte header; the file has {len(data)} bytes",
                             offset=0, hint="the file is truncated")
        magic, version, length = struct.unpack_from("<4sII", data, 0)
        if magic != _GLB_MAGIC:
            raise self.error("glb-header", f"expected the GLB magic 'glTF', found {magic!r}", offset=0)
        if version != 2:
            raise self.error("glb-header", f"GLB container version {version}, expected 2", offset=4)
        if length != len(data):
            raise self.error("glb-header", f"the header gives a length of {length} bytes, the file has {len(data)}",
                             offset=8, hint="the file is truncated" if length > len(data) else None)
        pos = 12
        json_doc = None
        while pos < length:
            if pos + 8 > length:
                raise self.error("glb-chunk", f"a chunk header needs 8 bytes, {length - pos} left", offset=pos)
            size, kind = struct.unpack_from("<II", data, pos)
            if pos + 8 + size > length:
                raise self.error("glb-chunk", f"chunk of {size} bytes runs past the end of the file "
                                 f"({length - pos - 8} bytes left)", offset=pos)
            body = data[pos + 8:pos + 8 + size]
            if json_doc is None:
                if kind != _CHUNK_JSON:
                    raise self.error("glb-chunk", f"the first chunk must be JSON (0x4E4F534A), found 0x{kind:08X}",
                                     offset=pos + 4)
                self.glb_chunks.append(("JSON", size))
                json_doc = self._parse_json_text(body, base_offset=pos + 8)
            elif kind == _CHUNK_BIN:
                if self.glb_bin is not None:
                    raise self.error("glb-chunk", "a GLB file holds at most one BIN chunk", offset=pos)
                self.glb_bin = body
                self.glb_chunks.append(("BIN", size))
            else:
                self.glb_chunks.append((f"0x{kind:08X}", size))   # unknown chunk types are skipped
            pos += 8 + size
        if json_doc is None:
            raise self.error("glb-chunk", "the GLB file has no JSON chunk", offset=12)
        return json_doc

    # -- buffers ----------------------------------------------------------------------------
    def buffer(self, index: int) -> bytes:
        if index in self._buffers:
            return self._buffers[index]
        path = ("buffers", index)
        spec = self.obj(self.items("buffers")[index], path)
        declared = self.field(spec, "byteLength", path, int)
        uri = self.field(spec, "uri", path, str, None)
        if uri is None:
            if self.glb_bin is None or index != 0:
                raise self.error("gltf-buffer", "buffer has no uri and there is no GLB BIN chunk for it", path)
            data = self.glb_bin
        elif uri.startswith("data:"):
            data = self._data_uri(uri, path + ("uri",))
        else:
            data = self._external(uri, path + ("uri",))
        if len(data) < declared:
            raise self.error("gltf-buffer", f"declares byteLength {declared} but holds {len(data)} bytes", path,
                             hint="the buffer is truncated")
        self._buffers[index] = data
        return data

    def _data_uri(self, uri: str, path: tuple) -> bytes:
        head, sep, payload = uri.partition(",")
        if not sep:
            raise self.error("gltf-buffer", "a data URI needs a ',' before its payload", path)
        if head.endswith(";base64"):
            try:
                return base64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError) as exc:
                raise self.error("gltf-buffer", f"the base64 payload does not decode ({exc})", path) from None
        return unquote_to_bytes(payload)

    def _external(self, uri: str, path: tuple) -> bytes:
        if re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", uri):
            raise self.error("gltf-buffer", f"buffer URI {uri!r} is not a relative file path", path,
                             hint="only data: URIs and files beside the glTF file are read")
        folder = self.path.resolve().parent
        target = (folder / unquote(uri)).resolve()
        if not target.is_relative_to(folder):
            raise self.error("gltf-buffer", f"buffer URI {uri!r} points outside the file's folder", path)
        try:
            return target.read_bytes()
        except OSError as exc:
            raise self.error("gltf-buffer", f"cannot read buffer file {uri!r}: {exc.strerror or exc}", path) from None

    # -- accessors --------------------------------------------------------------------------
    def accessor(self, index: int, path: tuple, types: Sequence[str] | None = None,
                 floats: bool = True) -> np.ndarray:
        """Accessor `index` as an array (count, width): float64 (normalised integers
        scaled to [0, 1] / [-1, 1]) when `floats`, else the integers as int64."""
        apath = ("accessors", index)
        spec = self.obj(self.items("accessors")[index], apath)
        ctype = self.field(spec, "componentType", apath, int)
        if ctype not in _COMPONENTS:
            raise self.error("gltf-accessor", f"unknown componentType {ctype}", apath + ("componentType",),
                             hint="expected one of 5120 5121 5122 5123 5125 5126")
        kind = self.field(spec, "type", apath, str)
        if kind not in _WIDTH:
            raise self.error("gltf-accessor", f"unknown type {kind!r}", apath + ("type",))
        if types is not None and kind not in types:
            raise self.error("gltf-accessor", f"is {kind}, expected {' or '.join(types)}", apath + ("type",),
                             hint=f"used at {_where(path)}")
        count = self.field(spec, "count", apath, int)
        if count < 1:
            raise self.error("gltf-accessor", f"count must be at least 1, found {count}", apath + ("count",))
        normalized = self.field(spec, "normalized", apath, bool, False)
        dtype, width = _COMPONENTS[ctype], _WIDTH[kind]
        view = self.ref(spec, "bufferView", apath, "bufferViews", None)
        if view is None:
            array = np.zeros((count, width), dtype=dtype)
        else:
            array = self._read_view(view, self.field(spec, "byteOffset", apath, int, 0), count, dtype, width, apath)
        sparse = self.field(spec, "sparse", apath, dict, None)
        if sparse is not None:
            array = self._apply_sparse(array, sparse, dtype, width, apath + ("sparse",))
        if floats:
            if ctype == 5126:
                out = array.astype(np.float64)
            elif normalized and ctype in _NORMALIZE:
                out = np.maximum(array.astype(np.float64) / _NORMALIZE[ctype], -1.0)
            else:
                raise self.error("gltf-accessor", f"holds integers (componentType {ctype}) where floats "
                                 "or normalised integers are expected", apath, hint=f"used at {_where(path)}")
            if not np.all(np.isfinite(out)):
                bad = int(np.argwhere(~np.isfinite(out))[0, 0])
                raise self.error("gltf-accessor", f"element {bad} is NaN or infinite", apath,
                                 hint=f"used at {_where(path)}")
            return out
        if ctype == 5126:
            raise self.error("gltf-accessor", "holds floats where integers are expected", apath,
                             hint=f"used at {_where(path)}")
        return array.astype(np.int64)

    def _read_view(self, view: int, offset: int, count: int, dtype: np.dtype, width: int,
                   apath: tuple) -> np.ndarray:
        vpath = ("bufferViews", view)
        vspec = self.obj(self.items("bufferViews")[view], vpath)
        buffer_index = self.ref(vspec, "buffer", vpath, "buffers")
        view_offset = self.field(vspec, "byteOffset", vpath, int, 0)
        view_length = self.field(vspec, "byteLength", vpath, int)
        element = dtype.itemsize * width
        stride = self.field(vspec, "byteStride", vpath, int, None) or element
        if stride < element:
            raise self.error("gltf-accessor", f"byteStride {stride} is smaller than an element ({element} bytes)",
                             vpath + ("byteStride",))
        data = self.buffer(buffer_index)
        if view_offset < 0 or view_length < 0 or view_offset + view_length > len(data):
            raise self.error("gltf-accessor", f"bytes {view_offset}..{view_offset + view_length} lie outside "
                             f"buffer {buffer_index} ({len(data)} bytes)", vpath)
        need = offset + stride * (count - 1) + element
        if offset < 0 or need > view_length:
            raise self.error("gltf-accessor", f"{count} elements of {element} bytes (stride {stride}) from byte "
                             f"{offset} need {need} bytes, the buffer view has {view_length}", apath,
                             hint="count, byteOffset or the buffer view's byteLength is wrong")
        if (view_offset + offset) % dtype.itemsize:
            # Misaligned data (not allowed by the spec, but cheap to tolerate): copy first.
            raw = bytes(data[view_offset + offset:view_offset + offset + need])
            base, start = raw, 0
        else:
            base, start = data, view_offset + offset
        array = np.ndarray((count, width), dtype=dtype, buffer=base, offset=start,
                           strides=(stride, dtype.itemsize))
        return array.copy()

    def _apply_sparse(self, array: np.ndarray, sparse: dict, dtype: np.dtype, width: int,
                      spath: tuple) -> np.ndarray:
        count = self.field(sparse, "count", spath, int)
        ispec = self.field(sparse, "indices", spath, dict)
        vspec = self.field(sparse, "values", spath, dict)
        ictype = self.field(ispec, "componentType", spath + ("indices",), int)
        if ictype not in (5121, 5123, 5125):
            raise self.error("gltf-accessor", f"sparse indices must be unsigned integers, found {ictype}",
                             spath + ("indices", "componentType"))
        indices = self._read_view(self.ref(ispec, "bufferView", spath + ("indices",), "bufferViews"),
                                  self.field(ispec, "byteOffset", spath + ("indices",), int, 0),
                                  count, _COMPONENTS[ictype], 1, spath + ("indices",))[:, 0].astype(np.int64)
        values = self._read_view(self.ref(vspec, "bufferView", spath + ("values",), "bufferViews"),
                                 self.field(vspec, "byteOffset", spath + ("values",), int, 0),
                                 count, dtype, width, spath + ("values",))
        if np.any(indices >= array.shape[0]):
            raise self.error("gltf-accessor", f"sparse index {int(indices.max())} is not below the accessor's "
                             f"count {array.shape[0]}", spath + ("indices",))
        array = array.copy()
        array[indices] = values
        return array

    # -- nodes ------------------------------------------------------------------------------
    @property
    def nodes(self) -> list:
        return self.items("nodes")

    def node(self, index: int) -> dict:
        return self.obj(self.nodes[index], ("nodes", index))

    @property
    def parents(self) -> list[int]:
        """Parent node of each node (-1 for roots), checked to be a forest."""
        if self._parents is None:
            parents = [-1] * len(self.nodes)
            for i in range(len(self.nodes)):
                path = ("nodes", i)
                for k, child in enumerate(self.field(self.node(i), "children", path, list, [])):
                    if not isinstance(child, int) or not 0 <= child < len(parents):
                        raise self.error("gltf-json", f"child {child!r} is not a node index", path + ("children", k))
                    if parents[child] != -1 or child == i:
                        raise self.error("gltf-json", f"node {child} has more than one parent", path + ("children", k))
                    parents[child] = i
            for i in range(len(parents)):        # a cycle never reaches a root
                seen, j = 0, i
                while j >= 0:
                    j, seen = parents[j], seen + 1
                    if seen > len(parents):
                        raise self.error("gltf-json", f"node {i} is part of a cycle of children", ("nodes", i))
            self._parents = parents
        return self._parents

    def node_name(self, index: int) -> str:
        name = self.field(self.node(index), "name", ("nodes", index), str, None)
        return name if name else f"node{index}"

    def node_trs(self, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(translation (3,), rotation (4,) w-first, scale (3,)) of a node."""
        node, path = self.node(index), ("nodes", index)
        if "matrix" in node:
            m = self.numbers(node, "matrix", path, 16, ()).reshape(4, 4).T     # column-major in glTF
            return _decompose(m)
        t = self.numbers(node, "translation", path, 3, (0.0, 0.0, 0.0))
        r = self.numbers(node, "rotation", path, 4, (0.0, 0.0, 0.0, 1.0))
        s = self.numbers(node, "scale", path, 3, (1.0, 1.0, 1.0))
        if np.linalg.norm(r) < 1e-6:
            raise self.error("gltf-json", "rotation is not a unit quaternion", path + ("rotation",))
        return t, Q.normalize(r[[3, 0, 1, 2]]), s

    def local_matrix(self, index: int) -> np.ndarray:
        t, r, s = self.node_trs(index)
        return _trs_matrix(t, r, s)

    def world_matrix(self, index: int) -> np.ndarray:
        m = np.eye(4)
        while index >= 0:
            m = self.local_matrix(index) @ m
            index = self.parents[index]
        return m

    # -- animations -------------------------------------------------------------------------
    def animation_names(self) -> list[str]:
        names = []
        for i, a in enumerate(self.items("animations")):
            name = self.field(self.obj(a, ("animations", i)), "name", ("animations", i), str, None)
            names.append(name if name else f"animation{i}")
        return names

    def animation_index(self, animation: str | int | None) -> int:
        names = self.animation_names()
        if not names:
            raise self.error("gltf-option", "the file has no animations", ("animations",))
        if animation is None:
            return 0
        if isinstance(animation, int) and not isinstance(animation, bool):
            if 0 <= animation < len(names):
                return animation
            raise self.error("gltf-option", f"animation index {animation} is out of range: the file has "
                             f"{len(names)} ({', '.join(map(repr, names))})", ("animations",))
        if animation in names:
            return names.index(animation)
        match = re.fullmatch(r"animation(\d+)", str(animation))
        if match and int(match.group(1)) < len(names):
            return int(match.group(1))
        raise self.error("gltf-option", f"no animation named {animation!r}", ("animations",),
                         hint=f"available: {', '.join(map(repr, names))}")

    def _key_times(self, index: int, path: tuple) -> np.ndarray:
        """Accessor `index` as checked key times (K,), read once per accessor: exporters
        share one input accessor among the samplers of an animation (read-only array)."""
        cache = self.__dict__.setdefault("_times", {})
        times = cache.get(index)
        if times is not None:
            return times
        times = self.accessor(index, path, ("SCALAR",))[:, 0]
        if np.any(np.diff(times) <= 0):
            bad = int(np.argmax(np.diff(times) <= 0)) + 1
            raise self.error("gltf-animation", f"key times must increase: key {bad} is at {times[bad]:g} s "
                             f"after {times[bad - 1]:g} s", path)
        if times[0] < 0:
            raise self.error("gltf-animation", f"key times must not be negative (first is {times[0]:g})", path)
        times = np.ascontiguousarray(times)
        times.flags.writeable = False
        cache[index] = times
        return times

    def sampler(self, a: int, s: int) -> tuple[np.ndarray, np.ndarray, Interpolation]:
        """Key times (K,), raw outputs (count, width) and interpolation of sampler s of animation a."""
        path = ("animations", a, "samplers", s)
        spec = self.obj(self.field(self.obj(self.items("animations")[a], ("animations", a)), "samplers",
                                   ("animations", a), list)[s], path)
        name = self.field(spec, "interpolation", path, str, "LINEAR")
        if name not in _INTERPOLATION:
            raise self.error("gltf-animation", f"unknown interpolation {name!r}", path + ("interpolation",),
                             hint="expected LINEAR, STEP or CUBICSPLINE")
        times = self._key_times(self.ref(spec, "input", path, "accessors"), path + ("input",))
        values = self.accessor(self.ref(spec, "output", path, "accessors"), path + ("output",))
        interp = _INTERPOLATION[name]
        expected = times.shape[0] * (3 if interp is Interpolation.CUBICSPLINE else 1)
        if values.shape[0] != expected:
            raise self.error("gltf-animation", f"{name} output has {values.shape[0]} elements for "
                             f"{times.shape[0]} key times, expected {expected}", path + ("output",))
        return times, values, interp


def animation_names(path: str | Path) -> list[str]:
    """Names of a file's animations (``animation<i>`` for unnamed ones), in file order."""
    return GltfFile(path).animation_names()


# ---------------------------------------------------------------------------------------
# Transforms
# ---------------------------------------------------------------------------------------
def _trs_matrix(t: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = Q.to_matrix(r) * s[None, :]
    m[:3, 3] = t
    return m


def _decompose(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TRS of an affine matrix (a negative determinant flips the x scale)."""
    t = m[:3, 3].copy()
    lin = m[:3, :3]
    s = np.linalg.norm(lin, axis=0)
    if np.linalg.det(lin) < 0:
        s[0] = -s[0]
    rot = lin / np.where(s == 0, 1.0, s)[None, :]
    return t, Q.from_matrix(rot), s


@dataclass(frozen=True)
class _Fold:
    """Transform of the non-joint nodes above a joint, applied to its local TRS."""

    matrix: np.ndarray        # (4, 4)
    rotation: np.ndarray      # (4,) w-first
    scale: np.ndarray         # (3,)

    @classmethod
    def of(cls, m: np.ndarray) -> "_Fold | None":
        if np.allclose(m, np.eye(4), atol=1e-12):
            return None
        _, r, s = _decompose(m)
        return cls(m, r, s)

    def translations(self, v: np.ndarray, points: bool = True) -> np.ndarray:
        out = v @ self.matrix[:3, :3].T
        return out + self.matrix[:3, 3] if points else out

    def rotations(self, q: np.ndarray) -> np.ndarray:
        return Q.multiply(np.broadcast_to(self.rotation, q.shape), q)

    def scales(self, s: np.ndarray) -> np.ndarray:
        return s * np.abs(self.scale)


# ---------------------------------------------------------------------------------------
# Rig
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Layout:
    """Which nodes are joints, their names, parents and folds."""

    nodes: tuple[int, ...]                 # joint -> node
    names: tuple[str, ...]
    parents: tuple[int, ...]               # joint -> parent joint
    folds: tuple[_Fold | None, ...]
    skin: int | None                       # the skin the joints come from

    def joint_of_node(self) -> dict[int, int]:
        return {n: j for j, n in enumerate(self.nodes)}


def _first_skin(doc: GltfFile) -> int | None:
    return 0 if doc.items("skins") else None


def _layout(doc: GltfFile) -> _Layout:
    parents = doc.parents
    skin = _first_skin(doc)
    if skin is not None:
        spath = ("skins", skin)
        spec = doc.obj(doc.items("skins")[skin], spath)
        joints = doc.field(spec, "joints", spath, list)
        if not joints:
            raise doc.error("gltf-skin", "a skin needs at least one joint", spath + ("joints",))
        for k, n in enumerate(joints):
            if not isinstance(n, int) or not 0 <= n < len(parents):
                raise doc.error("gltf-json", f"joint {n!r} is not a node index", spath + ("joints", k))
        if len(set(joints)) != len(joints):
            raise doc.error("gltf-skin", "a node is listed twice among the joints", spath + ("joints",))
        nodes = list(joints)
    else:
        wanted: set[int] = set()
        for a, anim in enumerate(doc.items("animations")):
            apath = ("animations", a)
            for c, channel in enumerate(doc.field(doc.obj(anim, apath), "channels", apath, list)):
                target = doc.field(doc.obj(channel, apath + ("channels", c)), "target", apath + ("channels", c), dict)
                node = doc.ref(target, "node", apath + ("channels", c, "target"), "nodes", None)
                if node is not None and target.get("path") in _PATHS:
                    while node >= 0 and node not in wanted:
                        wanted.add(node)
                        node = parents[node]
        if not wanted:
            wanted = set(range(len(parents)))
        nodes = _depth_first(doc, wanted)
        if not nodes:
            raise doc.error("gltf-skin", "the file has no nodes to make a rig from", ("nodes",))
    member = {n: j for j, n in enumerate(nodes)}
    joint_parents, folds = [], []
    for n in nodes:
        fold = np.eye(4)
        p = parents[n]
        while p >= 0 and p not in member:
            fold = doc.local_matrix(p) @ fold
            p = parents[p]
        joint_parents.append(member[p] if p >= 0 else -1)
        folds.append(_Fold.of(fold))
    return _Layout(tuple(nodes), tuple(_unique_names(doc, nodes)), tuple(joint_parents), tuple(folds), skin)


def _depth_first(doc: GltfFile, wanted: set[int]) -> list[int]:
    parents = doc.parents
    children: dict[int, list[int]] = {}
    for n, p in enumerate(parents):
        children.setdefault(p, []).append(n)
    order, stack = [], list(reversed(children.get(-1, [])))
    while stack:
        n = stack.pop()
        if n in wanted:
            order.append(n)
        kids = [int(c) for c in doc.field(doc.node(n), "children", ("nodes", n), list, [])]
        stack.extend(reversed(kids))
    return order


def _unique_names(doc: GltfFile, nodes: Sequence[int]) -> list[str]:
    names = [doc.node_name(n) for n in nodes]
    counts: dict[str, int] = {}
    for name in names:
        counts[name] = counts.get(name, 0) + 1
    return [f"{name}_{n}" if counts[name] > 1 else name for name, n in zip(names, nodes)]


def _joint_rest(doc: GltfFile, layout: _Layout, j: int, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t, r, s = doc.node_trs(layout.nodes[j])
    fold = layout.folds[j]
    if fold is not None:
        t, r, s = fold.translations(t[None])[0], fold.rotations(r[None])[0], fold.scales(s[None])[0]
    return t * scale, r, s


def _with_mirror_tables(rig: Rig) -> Rig:
    try:
        from ..mirror import with_mirror_tables
    except ImportError:          # graphrt.mirror not written yet: rig without mirror tables
        return rig
    return with_mirror_tables(rig)


def _build_rig(doc: GltfFile, layout: _Layout, scale: float) -> Rig:
    floats: list[FloatChannel] = []
    quats: list[QuatSlot] = []
    joints: list[Joint] = []
    for j, name in enumerate(layout.names):
        t, r, s = _joint_rest(doc, layout, j, scale)
        translation = tuple(range(len(floats), len(floats) + 3))
        floats += [FloatChannel(f"{name}.t{a}", FloatKind.TRANSLATION, a, j, rest=float(v)) for a, v in zip("xyz", t)]
        scales = tuple(range(len(floats), len(floats) + 3))
        floats += [FloatChannel(f"{name}.s{a}", FloatKind.SCALE, a, j, rest=float(v)) for a, v in zip("xyz", s)]
        rest = tuple(float(v) for v in r)
        quats.append(QuatSlot(name, j, rest))
        joints.append(Joint(name, layout.parents[j], tuple(float(v) for v in t), rest, tuple(float(v) for v in s),
                            translation=translation, quat=len(quats) - 1, scale=scales))
    rig = Rig(doc.path.stem, tuple(joints), tuple(floats), tuple(quats),
              mirror_mode=MirrorMode.MODEL_SPACE, mirror_plane="x", source=doc.file)
    return _with_mirror_tables(rig)


# ---------------------------------------------------------------------------------------
# Clip
# ---------------------------------------------------------------------------------------
def _split(values: np.ndarray, interp: Interpolation) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(values, in-tangents, out-tangents) of a sampler's output (K or 3K rows)."""
    if interp is Interpolation.CUBICSPLINE:
        triples = values.reshape(-1, 3, values.shape[1])
        return triples[:, 1], triples[:, 0], triples[:, 2]
    return values, None, None


def _channel_tracks(doc: GltfFile, a: int, c: int, channel: dict, layout: _Layout, joint_of: dict[int, int],
                    scale: float) -> tuple[list[FloatTrack], list[QuatTrack], float]:
    path = ("animations", a, "channels", c)
    target = doc.field(channel, "target", path, dict)
    target_path = doc.field(target, "path", path + ("target",), str)
    samplers = doc.field(doc.items("animations")[a], "samplers", ("animations", a), list)
    s = doc.field(channel, "sampler", path, int)
    if not 0 <= s < len(samplers):
        raise doc.error("gltf-json", f"refers to sampler {s}, the animation has {len(samplers)}", path + ("sampler",))
    node = doc.ref(target, "node", path + ("target",), "nodes", None)
    if target_path not in _PATHS + ("weights",):
        raise doc.error("gltf-animation", f"unknown target path {target_path!r}", path + ("target", "path"),
                        hint="expected translation, rotation, scale or weights")
    times, raw, interp = doc.sampler(a, s)
    end = float(times[-1])
    if target_path == "weights" or node is None or node not in joint_of:
        return [], [], end            # morph weights are ignored; non-joint nodes are not in the rig
    j = joint_of[node]
    name, fold = layout.names[j], layout.folds[j]
    width = 4 if target_path == "rotation" else 3
    if raw.shape[1] != width:
        raise doc.error("gltf-accessor", f"a {target_path} output needs {width} components, found {raw.shape[1]}",
                        ("animations", a, "samplers", s, "output"))
    values, tan_in, tan_out = _split(raw, interp)
    if target_path == "rotation":
        values = values[:, [3, 0, 1, 2]]
        tan_in = None if tan_in is None else tan_in[:, [3, 0, 1, 2]]
        tan_out = None if tan_out is None else tan_out[:, [3, 0, 1, 2]]
        if np.any(np.linalg.norm(values, axis=1) < 1e-6):
            raise doc.error("gltf-animation", "a rotation key is a zero quaternion",
                            ("animations", a, "samplers", s, "output"))
        if interp is not Interpolation.CUBICSPLINE:
            values = Q.normalize(values)
        if fold is not None:
            values = fold.rotations(values)
            tan_in = None if tan_in is None else fold.rotations(tan_in)
            tan_out = None if tan_out is None else fold.rotations(tan_out)
        return [], [QuatTrack(name, times, values, interp, tan_in, tan_out)], end
    if target_path == "translation":
        if fold is not None:
            values = fold.translations(values)
            tan_in = None if tan_in is None else fold.translations(tan_in, points=False)
            tan_out = None if tan_out is None else fold.translations(tan_out, points=False)
        values, tan_in, tan_out = (None if v is None else v * scale for v in (values, tan_in, tan_out))
        prefix = "t"
    else:
        if fold is not None:
            values = fold.scales(values)
            tan_in = None if tan_in is None else fold.scales(tan_in)
            tan_out = None if tan_out is None else fold.scales(tan_out)
        prefix = "s"
    tracks = [FloatTrack(f"{name}.{prefix}{axis}", times, values[:, k].copy(), interp,
                         None if tan_in is None else tan_in[:, k].copy(),
                         None if tan_out is None else tan_out[:, k].copy())
              for k, axis in enumerate("xyz")]
    return tracks, [], end


def _build_clip(doc: GltfFile, layout: _Layout, rig: Rig, a: int, scale: float) -> Clip:
    apath = ("animations", a)
    anim = doc.obj(doc.items("animations")[a], apath)
    channels = doc.field(anim, "channels", apath, list)
    if not channels:
        raise doc.error("gltf-animation", "the animation has no channels", apath + ("channels",))
    floats: dict[str, FloatTrack] = {}
    quats: dict[str, QuatTrack] = {}
    end = 0.0
    joint_of = layout.joint_of_node()
    for c, channel in enumerate(channels):
        f, q, last = _channel_tracks(doc, a, c, doc.obj(channel, apath + ("channels", c)), layout, joint_of, scale)
        end = max(end, last)
        floats.update((t.name, t) for t in f)      # a later channel on the same target wins
        quats.update((t.name, t) for t in q)
    float_tracks, quat_tracks = tuple(floats.values()), tuple(quats.values())
    rest_f = {f.name: f.rest for f in rig.floats}
    rest_q = {s.name: s.rest for s in rig.quats}
    return Clip(
        name=doc.animation_names()[a],
        float_names=tuple(floats),
        quat_names=tuple(quats),
        float_tracks=float_tracks,
        quat_tracks=quat_tracks,
        start=0.0,
        end=end,
        wrap="cycle",
        rest_floats=np.array([rest_f.get(n, 0.0) for n in floats], dtype=np.float64),
        rest_quats=np.array([rest_q.get(n, (1.0, 0.0, 0.0, 0.0)) for n in quats], dtype=np.float64).reshape(-1, 4),
        source=doc.file,
    )


# ---------------------------------------------------------------------------------------
# Skin
# ---------------------------------------------------------------------------------------
def _skinned_node(doc: GltfFile) -> int:
    for n in range(len(doc.nodes)):
        node = doc.node(n)
        if "mesh" in node and "skin" in node:
            return n
    raise doc.error("gltf-skin", "the file has no node with both a mesh and a skin", ("nodes",))


def _face_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (for meshes without a NORMAL attribute)."""
    p = positions[triangles]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normals = np.zeros_like(positions)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return normals / np.where(length > 0, length, 1.0)


def _primitive(doc: GltfFile, m: int, p: int, prim: dict) -> dict[str, np.ndarray]:
    path = ("meshes", m, "primitives", p)
    attrs = doc.field(prim, "attributes", path, dict)
    apath = path + ("attributes",)

    def attribute(key: str, types: tuple, floats: bool = True, required: bool = True) -> np.ndarray | None:
        if key not in attrs:
            if required:
                raise doc.error("gltf-skin", f"a skinned primitive needs the {key} attribute", apath)
            return None
        return doc.accessor(doc.ref(attrs, key, apath, "accessors"), apath + (key,), types, floats)

    out: dict[str, np.ndarray] = {"positions": attribute("POSITION", ("VEC3",))}
    count = out["positions"].shape[0]
    normals = attribute("NORMAL", ("VEC3",), required=False)
    joints = [attribute("JOINTS_0", ("VEC4",), floats=False)]
    weights = [attribute("WEIGHTS_0", ("VEC4",))]
    k = 1
    while f"JOINTS_{k}" in attrs and f"WEIGHTS_{k}" in attrs:
        joints.append(attribute(f"JOINTS_{k}", ("VEC4",), floats=False))
        weights.append(attribute(f"WEIGHTS_{k}", ("VEC4",)))
        k += 1
    out["joints"], out["weights"] = np.concatenate(joints, axis=1), np.concatenate(weights, axis=1)
    if "indices" in prim:
        indices = doc.accessor(doc.ref(prim, "indices", path, "accessors"), path + ("indices",), ("SCALAR",),
                               floats=False)[:, 0]
    else:
        indices = np.arange(count, dtype=np.int64)
    if indices.shape[0] % 3:
        raise doc.error("gltf-skin", f"{indices.shape[0]} indices do not make whole triangles", path + ("indices",))
    if indices.size and (indices.max() >= count or indices.min() < 0):
        raise doc.error("gltf-accessor", f"index {int(indices.max())} is not below the vertex count {count}",
                        path + ("indices",))
    for key, array in (("joints", out["joints"]), ("weights", out["weights"])):
        if array.shape[0] != count:
            raise doc.error("gltf-skin", f"{key} has {array.shape[0]} elements for {count} vertices", apath)
    if normals is not None and normals.shape[0] != count:
        raise doc.error("gltf-skin", f"NORMAL has {normals.shape[0]} elements for {count} vertices", apath)
    out["triangles"] = indices.reshape(-1, 3)
    out["normals"] = normals if normals is not None else _face_normals(out["positions"], out["triangles"])
    return out


def _build_skin(doc: GltfFile, layout: _Layout, scale: float) -> Skin:
    doc._check_extensions(("KHR_draco_mesh_compression",))
    n = _skinned_node(doc)
    node = doc.node(n)
    mesh = doc.ref(node, "mesh", ("nodes", n), "meshes")
    skin = doc.ref(node, "skin", ("nodes", n), "skins")
    spath = ("skins", skin)
    sspec = doc.obj(doc.items("skins")[skin], spath)
    skin_joints = doc.field(sspec, "joints", spath, list)
    ibm_index = doc.ref(sspec, "inverseBindMatrices", spath, "accessors", None)
    if ibm_index is None:
        ibm = np.tile(np.eye(4), (len(skin_joints), 1, 1))
    else:
        ibm = doc.accessor(ibm_index, spath + ("inverseBindMatrices",), ("MAT4",)).reshape(-1, 4, 4)
        ibm = np.transpose(ibm, (0, 2, 1))                 # column-major
        if ibm.shape[0] < len(skin_joints):
            raise doc.error("gltf-skin", f"{ibm.shape[0]} inverse bind matrices for {len(skin_joints)} joints",
                            spath + ("inverseBindMatrices",))
    joint_of = layout.joint_of_node()
    missing = [j for j in skin_joints if j not in joint_of]
    if missing:
        raise doc.error("gltf-skin", f"the skinned mesh uses skin {skin}, whose joints (nodes {missing[:5]}) are "
                        "not all in the rig (made from skin 0)", spath)
    to_rig = np.array([joint_of[j] for j in skin_joints], dtype=np.int64)
    # Joints of the rig outside this skin keep their rest world matrix as bind matrix.
    bind = np.array([doc.world_matrix(node_index) for node_index in layout.nodes])
    bind[to_rig] = np.linalg.inv(ibm[:len(skin_joints)])
    bind[:, :3, 3] *= scale
    mpath = ("meshes", mesh)
    prims = doc.field(doc.obj(doc.items("meshes")[mesh], mpath), "primitives", mpath, list)
    parts = []
    for p, prim in enumerate(prims):
        prim = doc.obj(prim, mpath + ("primitives", p))
        if doc.field(prim, "mode", mpath + ("primitives", p), int, 4) == 4:   # triangles only
            parts.append(_primitive(doc, mesh, p, prim))
    if not parts:
        raise doc.error("gltf-skin", "the skinned mesh has no triangle primitive (mode 4)", mpath + ("primitives",))
    width = max(part["joints"].shape[1] for part in parts)
    base, tris = 0, []
    for part in parts:
        tris.append(part["triangles"] + base)
        base += part["positions"].shape[0]
        pad = width - part["joints"].shape[1]
        part["joints"] = np.pad(part["joints"], ((0, 0), (0, pad)))
        part["weights"] = np.pad(part["weights"], ((0, 0), (0, pad)))
    joints = np.concatenate([part["joints"] for part in parts])
    if joints.size and (joints.max() >= len(skin_joints) or joints.min() < 0):
        raise doc.error("gltf-skin", f"JOINTS_0 holds joint {int(joints.max())}, the skin has {len(skin_joints)}",
                        mpath + ("primitives",))
    weights = np.concatenate([part["weights"] for part in parts])
    total = weights.sum(axis=1, keepdims=True)
    weights = weights / np.where(total > 0, total, 1.0)     # some files store sums well below 1
    return Skin(
        positions=np.concatenate([part["positions"] for part in parts]) * scale,
        normals=np.concatenate([part["normals"] for part in parts]),
        joints=to_rig[joints],
        weights=weights,
        triangles=np.concatenate(tris),
        bind_matrices=bind,
        source=doc.file,
    )


# ---------------------------------------------------------------------------------------
# Entry points
# ---------------------------------------------------------------------------------------
def _check_options(doc_path: str | Path, opts: dict) -> None:
    """An option no glTF reader takes is a programming error: TypeError (as in graphrt.formats)."""
    unknown = sorted(set(opts) - set(_OPTIONS))
    if unknown:
        raise TypeError(f"unknown glTF option(s) {', '.join(unknown)} for {doc_path}; "
                        f"glTF takes {', '.join(_OPTIONS)}")


# A graph often takes many clips from one glTF file (one animation each): the file is
# parsed, and its joint layout found, once per file version rather than once per clip.
# Entries are keyed by (path, mtime, size), so an edited file is read again; a parsed
# document is only read afterwards (its lazily filled buffer/parent caches are idempotent).
_OPEN_CAPACITY = 4
_open_cache: "OrderedDict[tuple, tuple[GltfFile, list]]" = OrderedDict()
_open_lock = threading.Lock()


def _open(path: str | Path) -> tuple[GltfFile, list]:
    """The parsed file and a one-element holder of its cached `_Layout` (or a fresh
    parse when the file cannot be stat'ed: the reader then reports the problem)."""
    try:
        st = Path(path).stat()
        key = (str(Path(path).resolve()), st.st_mtime_ns, st.st_size)
    except OSError:
        return GltfFile(path), [None]
    with _open_lock:
        hit = _open_cache.get(key)
        if hit is not None:
            _open_cache.move_to_end(key)
            return hit
    entry = (GltfFile(path), [None])
    with _open_lock:
        _open_cache[key] = entry
        while len(_open_cache) > _OPEN_CAPACITY:
            _open_cache.popitem(last=False)
    return entry


def _open_with_layout(path: str | Path) -> tuple[GltfFile, _Layout]:
    doc, holder = _open(path)
    if holder[0] is None:
        holder[0] = _layout(doc)
    return doc, holder[0]


def load_rig(path: str | Path, scale: float = 1.0, **opts) -> Rig:
    """The rig of a glTF file (see the module docstring). Raises FormatError."""
    _check_options(path, opts)
    doc, layout = _open_with_layout(path)
    return _build_rig(doc, layout, float(scale))


def load_clip(path: str | Path, rig: Rig | None = None, animation: str | int | None = None,
              scale: float = 1.0, **opts) -> Clip:
    """One animation of a glTF file as a clip (`animation`: name, ``animation<i>`` or
    index; the first by default). Without `rig` the clip's layout is its tracks (the
    animated channels); with `rig` it is bound to the rig's layout (`Clip.bind`).
    Raises FormatError, listing the names when one is wrong."""
    _check_options(path, opts)
    doc, layout = _open_with_layout(path)
    a = doc.animation_index(animation)
    own = _build_rig(doc, layout, float(scale)) if rig is None else rig
    clip = _build_clip(doc, layout, own, a, float(scale))
    return clip if rig is None else clip.bind(rig)


def load_skin(path: str | Path, scale: float = 1.0, **opts) -> Skin:
    """The first skinned mesh of a glTF file, its joint indices in the rig's order."""
    _check_options(path, opts)
    doc = GltfFile(path)
    return _build_skin(doc, _layout(doc), float(scale))


def describe(path: str | Path, rig: Rig | None = None, **opts) -> str:
    """A readable summary for `graphrt inspect`: container, rig, skin, animations.
    (`rig` and the loader options are accepted for a uniform call and not needed.)"""
    _check_options(path, opts)
    doc = GltfFile(path)
    layout = _layout(doc)
    rig = _build_rig(doc, layout, 1.0)
    asset = doc.root.get("asset", {})
    kind = "GLB" if doc.glb_chunks else "glTF JSON"
    lines = [f"glTF {doc.file} ({kind}, version {asset.get('version')}, generator {asset.get('generator', '?')})"]
    if doc.glb_chunks:
        lines.append("  chunks: " + ", ".join(f"{k} {n} B" for k, n in doc.glb_chunks))
    buffers = []
    for b in doc.items("buffers"):
        uri = b.get("uri") if isinstance(b, dict) else None
        buffers.append("GLB BIN" if uri is None else "embedded" if uri.startswith("data:") else repr(uri))
    lines.append(f"  nodes {len(doc.nodes)}, meshes {len(doc.items('meshes'))}, skins {len(doc.items('skins'))}, "
                 f"images {len(doc.items('images'))} (not read), buffers: {', '.join(buffers) or 'none'}")
    source = "skin 0" if layout.skin is not None else "animated nodes and their ancestors"
    folded = [layout.names[j] for j, f in enumerate(layout.folds) if f is not None]
    lines.append(f"  rig: {len(rig.joints)} joints from {source}; {rig.num_floats} floats, {rig.num_quats} quats"
                 + (f"; ancestor transforms folded into {', '.join(folded)}" if folded else ""))
    lines.append("  joints: " + ", ".join(layout.names[:12]) + (" …" if len(layout.names) > 12 else ""))
    if layout.skin is not None and not any("mesh" in doc.node(n) and "skin" in doc.node(n)
                                           for n in range(len(doc.nodes))):
        # a skin that no mesh uses (a rig shipped alone): nothing to read, nothing broken
        lines.append("  skinned mesh: none (no node has both a mesh and a skin)")
    elif layout.skin is not None:
        try:
            skin = _build_skin(doc, layout, 1.0)
            lines.append(f"  skinned mesh: {skin.positions.shape[0]} vertices, {skin.triangles.shape[0]} triangles, "
                         f"{skin.joints.shape[1]} influences per vertex")
        except FormatError as exc:
            lines.append(f"  skinned mesh: unreadable ({exc.errors[0].message})")
    names = doc.animation_names()
    lines.append(f"  animations: {len(names)}")
    for a, name in enumerate(names):
        clip = _build_clip(doc, layout, rig, a, 1.0)
        modes = sorted({t.interpolation.value for t in clip.float_tracks + clip.quat_tracks})
        keys = max((t.times.shape[0] for t in clip.float_tracks + clip.quat_tracks), default=0)
        channels = len(doc.items("animations")[a].get("channels", []))
        lines.append(f"    [{a}] {name!r}: {clip.duration:.3f} s, {channels} channel{'' if channels == 1 else 's'} "
                     f"({len(clip.float_tracks)} float, {len(clip.quat_tracks)} quat tracks), "
                     f"up to {keys} keys, {'/'.join(modes) or 'no tracks'}")
    return "\n".join(lines)
