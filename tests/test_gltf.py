"""glTF loader on every real .gltf/.glb under ../shared/data/gltf, plus corrupted copies.

The expected values come from an independent reading of each file written here
(plain struct/json, glTF Appendix C formulas), never from the loader itself.
"""
from __future__ import annotations

import base64
import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from conftest import SHARED_DATA, shared_file

from graphrt.clip import Interpolation
from graphrt.diagnostics import FormatError
from graphrt.formats import gltf
from graphrt.pose import Pose
from graphrt.sampling import FloatPack, QuatPack

# file -> (joints, vertices, triangles) ; joints for InterpolationTest = its animated nodes
FILES = {
    "RiggedSimple.gltf": (2, 96, 188),
    "RiggedFigure.gltf": (19, 370, 256),
    "CesiumMan.gltf": (19, 3273, 4672),
    "Fox.glb": (24, 1728, 576),
    "Fox/Fox.gltf": (24, 1728, 576),
    "InterpolationTest.glb": (9, None, None),
    "SimpleSkin.gltf": (2, 10, 8),
}
DURATIONS = {
    "RiggedSimple.gltf": {"animation0": 2.083},
    "RiggedFigure.gltf": {"animation0": 1.25},
    "CesiumMan.gltf": {"animation0": 2.0},
    "Fox.glb": {"Survey": 3.417, "Walk": 0.708, "Run": 1.158},
    "Fox/Fox.gltf": {"Survey": 3.417, "Walk": 0.708, "Run": 1.158},
    "SimpleSkin.gltf": {"animation0": 5.5},
    "InterpolationTest.glb": {"Step Scale": 1.667, "Linear Scale": 1.667, "CubicSpline Scale": 1.667,
                              "Step Rotation": 1.708, "CubicSpline Rotation": 1.708, "Linear Rotation": 1.708,
                              "Step Translation": 1.708, "CubicSpline Translation": 1.667,
                              "Linear Translation": 1.667},
}


# -- an independent, minimal reader -------------------------------------------------------
class Raw:
    """JSON + float32/uint accessors of a glTF file, read the plain way."""

    def __init__(self, path: Path):
        data = path.read_bytes()
        self.bin = None
        if data[:4] == b"glTF":
            json_len = struct.unpack("<I", data[12:16])[0]
            self.doc = json.loads(data[20:20 + json_len])
            rest = data[20 + json_len:]
            if rest:
                self.bin = rest[8:8 + struct.unpack("<I", rest[:4])[0]]
        else:
            self.doc = json.loads(data)
        self.folder = path.parent

    def buffer(self, i: int) -> bytes:
        uri = self.doc["buffers"][i].get("uri")
        if uri is None:
            return self.bin
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        return (self.folder / uri).read_bytes()

    def accessor(self, i: int) -> np.ndarray:
        acc = self.doc["accessors"][i]
        view = self.doc["bufferViews"][acc["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc["type"]]
        dtype = {5126: "<f4", 5123: "<u2", 5121: "u1"}[acc["componentType"]]
        item = np.dtype(dtype).itemsize * width
        stride = view.get("byteStride", item)
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        buf = self.buffer(view["buffer"])
        rows = [np.frombuffer(buf, dtype, width, start + k * stride) for k in range(acc["count"])]
        return np.array(rows, dtype=np.float64)

    def node_trs(self, n: int):
        node = self.doc["nodes"][n]
        if "matrix" in node:
            return np.array(node["matrix"]).reshape(4, 4).T
        return (np.array(node.get("translation", [0, 0, 0]), float),
                np.array(node.get("rotation", [0, 0, 0, 1]), float),
                np.array(node.get("scale", [1, 1, 1]), float))

    def parents(self) -> dict[int, int]:
        return {c: i for i, n in enumerate(self.doc["nodes"]) for c in n.get("children", [])}


def quat_xyzw_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def trs_matrix(t, r_xyzw, s) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_xyzw_matrix(np.asarray(r_xyzw)) @ np.diag(s)
    m[:3, 3] = t
    return m


def appendix_c(times, out, interp, t):
    """glTF Appendix C sampler at one time t; `out` is the raw output (K or 3K rows)."""
    t = min(max(t, times[0]), times[-1])
    k = max(0, min(int(np.searchsorted(times, t, side="right")) - 1, len(times) - 2)) if len(times) > 1 else 0
    if len(times) == 1:
        return out[1] if interp == "CUBICSPLINE" else out[0]
    dt = times[k + 1] - times[k]
    u = (t - times[k]) / dt
    if interp == "STEP":
        return out[k + 1] if t >= times[k + 1] else out[k]
    if interp == "LINEAR":
        a, b = out[k], out[k + 1]
        if len(a) == 4:           # slerp, short way
            if np.dot(a, b) < 0:
                b = -b
            a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
            th = np.arccos(np.clip(np.dot(a, b), -1, 1))
            return a if th < 1e-9 else (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)
        return (1 - u) * a + u * b
    v0, b0 = out[3 * k + 1], out[3 * k + 2]
    a1, v1 = out[3 * (k + 1)], out[3 * (k + 1) + 1]
    p = ((2 * u**3 - 3 * u**2 + 1) * v0 + (u**3 - 2 * u**2 + u) * dt * b0
         + (-2 * u**3 + 3 * u**2) * v1 + (u**3 - u**2) * dt * a1)
    return p / np.linalg.norm(p) if len(p) == 4 else p


def raw_world(raw: Raw, animation: int, t: float) -> dict[int, np.ndarray]:
    """World matrix of every node at time t, animated per glTF (independent route)."""
    trs = {n: raw.node_trs(n) for n in range(len(raw.doc["nodes"]))}
    trs = {n: (list(v) if isinstance(v, tuple) else v) for n, v in trs.items()}
    anim = raw.doc["animations"][animation]
    for ch in anim["channels"]:
        s = anim["samplers"][ch["sampler"]]
        node, path = ch["target"]["node"], ch["target"]["path"]
        value = appendix_c(raw.accessor(s["input"])[:, 0], raw.accessor(s["output"]),
                           s.get("interpolation", "LINEAR"), t)
        trs[node][("translation", "rotation", "scale").index(path)] = value
    local = {n: (v if isinstance(v, np.ndarray) else trs_matrix(*v)) for n, v in trs.items()}
    parents = raw.parents()
    world = {}

    def get(n):
        if n not in world:
            world[n] = local[n] if n not in parents else get(parents[n]) @ local[n]
        return world[n]
    for n in local:
        get(n)
    return world


def pose_at(rig, clip, times: np.ndarray) -> Pose:
    """The rig's pose at `times`: rest values overwritten by the clip's sampled tracks."""
    pose = rig.rest_pose(len(times))
    if clip.float_tracks:
        cols = [rig.float_index(n) for n in clip.float_names]
        pose.floats[:, cols] = FloatPack.build(clip.float_tracks).sample(times)
    if clip.quat_tracks:
        cols = [rig.quat_index(n) for n in clip.quat_names]
        pose.quats[:, cols] = QuatPack.build(clip.quat_tracks).sample(times)
    return pose


# -- tests on every file ---------------------------------------------------------------------
def test_every_gltf_file_is_listed():
    folder = SHARED_DATA / "gltf"
    if folder.exists():
        found = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.suffix in (".gltf", ".glb"))
        assert found == sorted(FILES)


@pytest.mark.parametrize("name", sorted(FILES))
def test_rig_and_animations(name):
    path = shared_file(f"gltf/{name}")
    raw = Raw(path)
    rig = gltf.load_rig(path)
    joints = FILES[name][0]
    assert len(rig.joints) == joints and rig.num_quats == joints and rig.num_floats == 6 * joints
    if raw.doc.get("skins"):
        skin_nodes = raw.doc["skins"][0]["joints"]
        names = [raw.doc["nodes"][n].get("name") or f"node{n}" for n in skin_nodes]
        assert rig.joint_names == names
    assert gltf.animation_names(path) == list(DURATIONS[name])
    for a, (anim_name, duration) in enumerate(DURATIONS[name].items()):
        by_name = gltf.load_clip(path, animation=anim_name)
        by_index = gltf.load_clip(path, animation=a)
        assert by_name.name == by_index.name == anim_name
        assert by_name.start == 0.0 and by_name.end == pytest.approx(duration, abs=1e-3)
        assert by_name.wrap == "cycle"
        last = max(raw.accessor(s["input"]).max() for s in raw.doc["animations"][a]["samplers"])
        assert by_name.end == pytest.approx(last, abs=1e-12)
        assert set(by_name.float_names) <= set(rig.float_names)
        assert set(by_name.quat_names) <= set(rig.quat_names)


@pytest.mark.parametrize("name", sorted(FILES))
def test_forward_kinematics_matches_gltf_world_matrices(name):
    """Sampled clip + rig FK == glTF node world matrices (covers folding of ancestors)."""
    path = shared_file(f"gltf/{name}")
    raw = Raw(path)
    rig = gltf.load_rig(path)
    nodes = raw.doc["skins"][0]["joints"] if raw.doc.get("skins") else None
    for a, anim_name in enumerate(DURATIONS[name]):
        clip = gltf.load_clip(path, animation=a)
        times = np.array([0.0, 0.37 * clip.end, 0.5 * clip.end, clip.end, clip.end + 1])
        world = rig.forward_kinematics(pose_at(rig, clip, times))
        for k, t in enumerate(times):
            expected = raw_world(raw, a, t)
            if nodes is None:
                nodes_here = [n for n, node in enumerate(raw.doc["nodes"])
                              if (node.get("name") or f"node{n}") in rig.joint_names]
                order = [rig.joint_index(raw.doc["nodes"][n].get("name") or f"node{n}") for n in nodes_here]
            else:
                nodes_here, order = nodes, range(len(nodes))
            got = world[k, list(order)]
            want = np.array([expected[n] for n in nodes_here])
            np.testing.assert_allclose(got, want, atol=2e-5, err_msg=f"{anim_name} at t={t}")


def test_fox_glb_and_gltf_give_identical_clips():
    glb, text = shared_file("gltf/Fox.glb"), shared_file("gltf/Fox/Fox.gltf")
    ra, rb = gltf.load_rig(glb), gltf.load_rig(text)
    assert ra.joints == rb.joints and ra.floats == rb.floats and ra.quats == rb.quats
    for name in ("Survey", "Walk", "Run"):
        a, b = gltf.load_clip(glb, animation=name), gltf.load_clip(text, animation=name)
        assert a.float_names == b.float_names and a.quat_names == b.quat_names and a.end == b.end
        for ta, tb in zip(a.float_tracks + a.quat_tracks, b.float_tracks + b.quat_tracks):
            assert ta.name == tb.name and ta.interpolation == tb.interpolation
            np.testing.assert_array_equal(ta.times, tb.times)
            np.testing.assert_array_equal(ta.values, tb.values)


@pytest.mark.parametrize("name", ["Fox.glb", "SimpleSkin.gltf", "InterpolationTest.glb", "RiggedFigure.gltf"])
def test_sampler_values_at_and_between_keys(name):
    """Unfolded joints: every channel's values at its keys equal the accessor data, and at
    fractions 0.25/0.5/0.8 between keys the Appendix C value."""
    path = shared_file(f"gltf/{name}")
    raw = Raw(path)
    rig = gltf.load_rig(path)
    folded = {n for n, node in enumerate(raw.doc["nodes"]) if "matrix" in node}
    checked = 0
    for a, anim in enumerate(raw.doc["animations"]):
        clip = gltf.load_clip(path, animation=a)
        for ch in anim["channels"]:
            node, target = ch["target"]["node"], ch["target"]["path"]
            parents = raw.parents()
            if node in folded or parents.get(node) in folded or (parents.get(parents.get(node, -1)) in folded):
                continue
            s = anim["samplers"][ch["sampler"]]
            interp = s.get("interpolation", "LINEAR")
            times, out = raw.accessor(s["input"])[:, 0], raw.accessor(s["output"])
            keys = out[1::3] if interp == "CUBICSPLINE" else out
            joint = raw.doc["nodes"][node].get("name") or f"node{node}"
            between = np.concatenate([times[:-1] + f * np.diff(times) for f in (0.25, 0.5, 0.8)])
            sample_times = np.concatenate([times, between])
            expected = np.array([appendix_c(times, out, interp, t) for t in sample_times])
            if target == "rotation":
                track = next(t for t in clip.quat_tracks if t.name == joint)
                got = QuatPack.build([track]).sample(sample_times)[:, 0][:, [1, 2, 3, 0]]   # to xyzw
                norm_keys = keys / np.linalg.norm(keys, axis=1, keepdims=True)
                if interp != "CUBICSPLINE":
                    np.testing.assert_allclose(np.abs(np.sum(got[:len(times)] * norm_keys, axis=1)), 1.0, atol=1e-12)
                np.testing.assert_allclose(np.abs(np.sum(got * expected, axis=1)), 1.0, atol=1e-9)
            else:
                prefix = "t" if target == "translation" else "s"
                tracks = [next(t for t in clip.float_tracks if t.name == f"{joint}.{prefix}{ax}") for ax in "xyz"]
                got = FloatPack.build(tracks).sample(sample_times)
                np.testing.assert_allclose(got[:len(times)], keys, atol=1e-12)
                np.testing.assert_allclose(got, expected, atol=1e-9)
            assert tracks[0].interpolation if target != "rotation" else track.interpolation
            checked += 1
    assert checked > 0


def test_interpolation_test_hand_values():
    """The three modes on translation, rotation and scale, at t = midway between keys 1 and 2."""
    path = shared_file("gltf/InterpolationTest.glb")
    raw = Raw(path)
    modes = {"Step": Interpolation.STEP, "Linear": Interpolation.LINEAR, "CubicSpline": Interpolation.CUBICSPLINE}
    for a, anim in enumerate(raw.doc["animations"]):
        mode, target = anim["name"].split()
        clip = gltf.load_clip(path, animation=anim["name"])
        s = anim["samplers"][0]
        times, out = raw.accessor(s["input"])[:, 0], raw.accessor(s["output"])
        mid = (times[1] + times[2]) / 2
        if target == "Rotation":
            (track,) = clip.quat_tracks
            q = QuatPack.build([track]).sample(np.array([mid]))[0, 0]
            q = q[[1, 2, 3, 0]]
        else:
            q = FloatPack.build(clip.float_tracks).sample(np.array([mid]))[0]
        assert (clip.quat_tracks or clip.float_tracks)[0].interpolation is modes[mode]
        if mode == "Step":
            v = out[1] / (np.linalg.norm(out[1]) if target == "Rotation" else 1.0)
        elif mode == "Linear" and target != "Rotation":
            v = (out[1] + out[2]) / 2
        elif mode == "Linear":
            a1, a2 = out[1] / np.linalg.norm(out[1]), out[2] / np.linalg.norm(out[2])
            if np.dot(a1, a2) < 0:
                a2 = -a2
            v = (a1 + a2) / np.linalg.norm(a1 + a2)           # slerp at u = 0.5
        else:
            # Hermite at u = 1/2: h00 = h01 = 1/2, h10 = 1/8, h11 = -1/8
            dt = times[2] - times[1]
            v = 0.5 * out[4] + 0.125 * dt * out[5] + 0.5 * out[7] - 0.125 * dt * out[6]
            if target == "Rotation":
                v = v / np.linalg.norm(v)
            else:
                assert np.all(out[[3, 5, 6, 8]] == 0)          # the file's tangents are zero here
        if target == "Rotation":
            assert abs(abs(np.dot(q, v)) - 1) < 1e-9, (anim["name"], q, v)
        else:
            np.testing.assert_allclose(q, v, atol=1e-9, err_msg=anim["name"])


def test_simpleskin_keys():
    path = shared_file("gltf/SimpleSkin.gltf")
    raw = Raw(path)
    clip = gltf.load_clip(path)
    (track,) = clip.quat_tracks
    assert track.name == "node2" and track.interpolation is Interpolation.LINEAR
    np.testing.assert_allclose(track.times, np.arange(12) * 0.5, atol=1e-7)
    data = raw.accessor(raw.doc["animations"][0]["samplers"][0]["output"])
    assert abs(np.linalg.norm(data, axis=1).max() - 1.00023) < 1e-4          # the file's slightly-off keys
    np.testing.assert_allclose(track.values, (data / np.linalg.norm(data, axis=1, keepdims=True))[:, [3, 0, 1, 2]])
    pack = QuatPack.build([track])
    # equal consecutive keys at 1.0 and 1.5 s: constant in between
    np.testing.assert_allclose(pack.sample(np.array([1.1, 1.3, 1.45])), pack.sample(np.array([1.0] * 3)), atol=1e-12)
    # rotation about z only, between -90° and +90°
    q = pack.sample(np.linspace(0, 5.5, 45))[:, 0]
    np.testing.assert_allclose(q[:, 1:3], 0.0, atol=1e-7)
    angles = 2 * np.arctan2(q[:, 3], q[:, 0])
    assert angles.max() == pytest.approx(np.pi / 2, abs=1e-3) and angles.min() == pytest.approx(-np.pi / 2, abs=1e-3)


@pytest.mark.parametrize("name", [n for n, v in FILES.items() if v[1] is not None])
def test_load_skin(name):
    path = shared_file(f"gltf/{name}")
    raw = Raw(path)
    _, vertices, triangles = FILES[name]
    rig, skin = gltf.load_rig(path), gltf.load_skin(path)
    assert skin.positions.shape == (vertices, 3) and skin.triangles.shape == (triangles, 3)
    assert skin.normals.shape == (vertices, 3)
    np.testing.assert_allclose(np.linalg.norm(skin.normals, axis=1), 1.0, atol=1e-3)
    assert skin.joints.max() < len(rig.joints) and skin.bind_matrices.shape == (len(rig.joints), 4, 4)
    sk = raw.doc["skins"][0]
    mesh_node = next(n for n in raw.doc["nodes"] if "skin" in n)
    prim = raw.doc["meshes"][mesh_node["mesh"]]["primitives"][0]
    # weights are normalised per vertex (CesiumMan/RiggedFigure store sums down to 0.18)
    np.testing.assert_allclose(skin.weights.sum(axis=1), 1.0, atol=1e-12)
    file_weights = raw.accessor(prim["attributes"]["WEIGHTS_0"])
    np.testing.assert_allclose(skin.weights, file_weights / file_weights.sum(axis=1, keepdims=True))
    np.testing.assert_array_equal(skin.joints, raw.accessor(prim["attributes"]["JOINTS_0"]))
    np.testing.assert_allclose(skin.positions, raw.accessor(prim["attributes"]["POSITION"]))
    if "inverseBindMatrices" in sk:
        ibm = raw.accessor(sk["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
        np.testing.assert_allclose(skin.bind_matrices @ ibm, np.broadcast_to(np.eye(4), ibm.shape), atol=1e-5)
    # skinning the rest pose: W_rest · IBM applied to each vertex (identity for most files;
    # for the COLLADA2GLTF files, the Z-up → Y-up matrix of the top node)
    verts = rig.skin(rig.rest_pose(), skin)[0]
    top = raw.doc["nodes"][0]
    to_world = np.array(top["matrix"]).reshape(4, 4).T if "matrix" in top else np.eye(4)
    expected = skin.positions @ to_world[:3, :3].T + to_world[:3, 3]
    np.testing.assert_allclose(verts, expected, atol=1e-3 * np.abs(skin.positions).max())


def test_scale_option():
    path = shared_file("gltf/Fox.glb")
    rig, small = gltf.load_rig(path), gltf.load_rig(path, scale=0.01)
    for a, b in zip(rig.floats, small.floats):
        assert b.rest == pytest.approx(a.rest * (0.01 if ".t" in a.name else 1.0))
    clip, clip_s = gltf.load_clip(path, animation="Walk"), gltf.load_clip(path, animation="Walk", scale=0.01)
    for ta, tb in zip(clip.float_tracks, clip_s.float_tracks):
        np.testing.assert_allclose(tb.values, ta.values * 0.01)
    skin, skin_s = gltf.load_skin(path), gltf.load_skin(path, scale=0.01)
    np.testing.assert_allclose(skin_s.positions, skin.positions * 0.01)


def test_clip_bound_to_rig():
    path = shared_file("gltf/Fox.glb")
    rig = gltf.load_rig(path)
    clip = gltf.load_clip(path, rig=rig, animation="Walk")
    assert list(clip.float_names) == rig.float_names and list(clip.quat_names) == rig.quat_names
    free = gltf.load_clip(path, animation="Walk")
    pose = clip.evaluate(np.array([0.3]))
    np.testing.assert_allclose(pose.quats[0, [rig.quat_index(n) for n in free.quat_names]],
                               QuatPack.build(free.quat_tracks).sample(np.array([0.3]))[0])
    assert pose.floats[0, rig.float_index("b_Head_05.sx")] == pytest.approx(1.0)


def test_describe_lists_animations():
    text = gltf.describe(shared_file("gltf/Fox.glb"))
    assert "'Survey': 3.417 s" in text and "'Walk'" in text and "'Run'" in text and "24 joints" in text
    text = gltf.describe(shared_file("gltf/InterpolationTest.glb"))
    assert "cubicspline" in text and "step" in text


def test_project_gltf_writer_round_trip(tmp_path):
    from graphrt.formats.gltf_writer import GltfAnimation, GltfNode, GltfTrack, write_gltf
    half = np.sqrt(0.5)
    nodes = [GltfNode("hips", -1, (0, 1, 0)), GltfNode("spine", 0, (0, 0.2, 0), (half, 0, half, 0))]
    track = GltfTrack(1, "rotation", np.array([0.0, 0.5, 1.0]),
                      np.array([[1, 0, 0, 0], [half, half, 0, 0], [0, 1, 0, 0]]), "STEP")
    move = GltfTrack(0, "translation", np.array([0.0, 1.0]), np.array([[0, 1, 0], [2, 1, 0]]))
    path = write_gltf(tmp_path / "tiny.gltf", nodes, [GltfAnimation("wave", [track, move])])
    rig = gltf.load_rig(path)
    assert rig.joint_names == ["hips", "spine"] and rig.joints[1].parent == 0
    assert rig.quats[1].rest == pytest.approx((half, 0, half, 0), abs=1e-7)
    clip = gltf.load_clip(path, animation="wave")
    q = QuatPack.build(clip.quat_tracks).sample(np.array([0.4, 0.5, 2.0]))[:, 0]
    np.testing.assert_allclose(q, [[1, 0, 0, 0], [half, half, 0, 0], [0, 1, 0, 0]], atol=1e-7)
    f = FloatPack.build(clip.float_tracks).sample(np.array([0.25]))[0]
    np.testing.assert_allclose(f, [0.5, 1.0, 0.0], atol=1e-7)


# -- bad input -----------------------------------------------------------------------------
def expect_error(path, code, loader=gltf.load_clip, **kw):
    with pytest.raises(FormatError) as info:
        loader(path, **kw)
    diag = info.value.errors[0]
    assert diag.code == code, diag.format()
    assert diag.file == str(path)
    return diag


def glb_parts(data: bytes) -> tuple[dict, bytes]:
    json_len = struct.unpack("<I", data[12:16])[0]
    doc = json.loads(data[20:20 + json_len])
    rest = data[20 + json_len:]
    return doc, rest[8:8 + struct.unpack("<I", rest[:4])[0]]


def make_glb(doc: dict, binary: bytes) -> bytes:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def test_glb_header_and_chunks(tmp_path):
    data = shared_file("gltf/InterpolationTest.glb").read_bytes()
    cases = {
        "magic": (b"gltF" + data[4:], "glb-header", 0),
        "version": (data[:4] + struct.pack("<I", 1) + data[8:], "glb-header", 4),
        "length": (data[:8] + struct.pack("<I", len(data) + 4) + data[12:], "glb-header", 8),
        "chunk": (data[:12] + struct.pack("<I", len(data)) + data[16:], "glb-chunk", 12),
        "json-kind": (data[:16] + b"BIN\0" + data[20:], "glb-chunk", 16),
    }
    for label, (bad, code, offset) in cases.items():
        path = tmp_path / f"{label}.glb"
        path.write_bytes(bad)
        diag = expect_error(path, code)
        assert diag.offset == offset, (label, diag.format())
    # a broken JSON chunk reports the byte offset inside the file
    path = tmp_path / "json.glb"
    path.write_bytes(data[:20] + b"{]" + data[22:])
    diag = expect_error(path, "gltf-json")
    assert diag.offset == 21


@pytest.mark.parametrize("name", sorted(FILES))
def test_truncated_real_files(tmp_path, name):
    data = shared_file(f"gltf/{name}").read_bytes()
    for fraction in (0.0005, 0.01, 0.2, 0.5, 0.9, 0.999):
        cut = max(1, int(len(data) * fraction))
        path = tmp_path / f"cut{cut}{Path(name).suffix}"
        path.write_bytes(data[:cut])
        with pytest.raises(FormatError) as info:
            gltf.load_clip(path)
        diag = info.value.errors[0]
        assert diag.code in ("glb-header", "glb-chunk", "gltf-json"), diag.format()
        assert diag.offset is not None or diag.line > 0, diag.format()


def corrupt_gltf(tmp_path: Path, edit, name: str = "SimpleSkin.gltf") -> Path:
    doc = json.loads(shared_file(f"gltf/{name}").read_text())
    edit(doc)
    path = tmp_path / "bad.gltf"
    path.write_text(json.dumps(doc))
    return path


def _set(path: tuple, value):
    def edit(doc):
        obj = doc
        for key in path[:-1]:
            obj = obj[key]
        if value is KeyError:
            del obj[path[-1]]
        else:
            obj[path[-1]] = value
    return edit


@pytest.mark.parametrize("path, value, code, where", [
    (("animations", 0, "samplers", 0, "interpolation"), "CUBIC", "gltf-animation",
     ("animations", 0, "samplers", 0, "interpolation")),
    (("buffers", 3, "uri"), "data:application/gltf-buffer;base64,@@@", "gltf-buffer", ("buffers", 3, "uri")),
    (("buffers", 3, "byteLength"), 100000, "gltf-buffer", ("buffers", 3)),
    (("accessors", 5, "count"), 1000, "gltf-accessor", ("accessors", 5)),
    (("accessors", 5, "componentType"), 5130, "gltf-accessor", ("accessors", 5, "componentType")),
    (("accessors", 6, "type"), "VEC3", "gltf-accessor", ("animations", 0, "samplers", 0, "output")),
    (("animations", 0, "samplers", 0, "output"), 99, "gltf-json", ("animations", 0, "samplers", 0, "output")),
    (("animations", 0, "channels", 0, "sampler"), "0", "gltf-json", ("animations", 0, "channels", 0, "sampler")),
    (("asset", "version"), "1.0", "gltf-version", ("asset", "version")),
    (("bufferViews", 4, "byteOffset"), 200, "gltf-accessor", ("bufferViews", 4)),
    (("nodes", 1, "children"), [1], "gltf-json", ("nodes", 1, "children", 0)),
    (("buffers", 3, "uri"), "../../outside.bin", "gltf-buffer", ("buffers", 3, "uri")),
    (("buffers", 3, "uri"), "https://example.com/x.bin", "gltf-buffer", ("buffers", 3, "uri")),
    (("buffers", 3, "uri"), "missing.bin", "gltf-buffer", ("buffers", 3, "uri")),
    (("accessors", 6, "bufferView"), KeyError, "gltf-animation", None),
    (("animations", 0, "channels"), [], "gltf-animation", ("animations", 0, "channels")),
    (("extensionsRequired",), ["EXT_meshopt_compression"], "gltf-extension", ("extensionsRequired", 0)),
])
def test_corrupted_gltf_fields(tmp_path, path, value, code, where):
    diag = expect_error(corrupt_gltf(tmp_path, _set(path, value)), code)
    if where is not None:
        assert diag.path == where, diag.format()
        assert diag.path_str() in diag.message


def test_nan_and_decreasing_key_times(tmp_path):
    src = shared_file("gltf/InterpolationTest.glb")
    doc, binary = glb_parts(src.read_bytes())
    acc = doc["accessors"][56]                 # Linear Translation input
    view = doc["bufferViews"][acc["bufferView"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    times = np.frombuffer(binary, "<f4", acc["count"], start).copy()
    for label, new, code in (("nan", np.float32("nan"), "gltf-accessor"), ("back", times[0], "gltf-animation")):
        changed = times.copy()
        changed[2] = new
        bad = binary[:start] + changed.tobytes() + binary[start + changed.nbytes:]
        path = tmp_path / f"{label}.glb"
        path.write_bytes(make_glb(doc, bad))
        diag = expect_error(path, code, animation="Linear Translation")
        assert diag.path[:2] in (("accessors", 56), ("animations", 8)), diag.format()


def test_external_buffer_missing_and_wrong_animation(tmp_path):
    folder = tmp_path / "fox"
    folder.mkdir()
    shutil.copy(shared_file("gltf/Fox/Fox.gltf"), folder / "Fox.gltf")
    diag = expect_error(folder / "Fox.gltf", "gltf-buffer")
    assert diag.path == ("buffers", 0, "uri")
    diag = expect_error(shared_file("gltf/Fox.glb"), "gltf-option", animation="Jog")
    assert "'Survey'" in diag.hint and "'Run'" in diag.hint
    expect_error(shared_file("gltf/Fox.glb"), "gltf-option", animation=7)
    with pytest.raises(TypeError, match="quaternions"):
        gltf.load_rig(shared_file("gltf/Fox.glb"), quaternions=True)
    expect_error(shared_file("gltf/InterpolationTest.glb"), "gltf-skin", loader=gltf.load_skin)
    expect_error(tmp_path / "absent.glb", "gltf-io")
