"""BVH loader on every real file under ../shared/data/bvh, plus corrupted copies."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from conftest import SHARED_DATA, shared_file

from graphrt.diagnostics import FormatError
from graphrt.formats import bvh
from graphrt.rig import FloatKind, MirrorMode
from graphrt.sampling import FloatPack, QuatPack

# name -> (joints with channels, End Sites, channels, frames, frame time) per SOURCES.md
FILES = {
    "02_01.bvh": (31, 7, 96, 344, 0.0083333),
    "cmu_12_01_walk.bvh": (31, 7, 96, 524, 0.0083333),
    "131_01.bvh": (31, 7, 96, 994, 0.0083333),
    "131_03.bvh": (31, 7, 96, 1102, 0.0083333),
    "102_01.bvh": (31, 7, 96, 277, 0.0083333),
    "002_03.bvh": (101, 41, 306, 86, 0.016667),
}


def wrap(a: np.ndarray) -> np.ndarray:
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


class Independent:
    """A deliberately naive second reading of a BVH file: channel names and frame rows."""

    def __init__(self, path: Path):
        text = path.read_bytes().decode("latin-1")
        lines = [ln for ln in re.split(r"\r\n|\r|\n", text)]
        self.channels: list[str] = []
        joint = None
        motion_at = None
        for k, ln in enumerate(lines):
            words = ln.split()
            if not words:
                continue
            if words[0] in ("ROOT", "JOINT"):
                joint = words[1]
            elif words[0] == "CHANNELS":
                for w in words[2:]:
                    kind = "t" if w.endswith("position") else "r"
                    self.channels.append(f"{joint}.{kind}{w[0].lower()}")
            elif words[0] == "MOTION":
                motion_at = k
                break
        self.frames = int(lines[motion_at + 1].split(":")[1])
        self.frame_time = float(lines[motion_at + 2].split(":")[1])
        self.rows = [ln for ln in lines[motion_at + 3:] if ln.strip()]

    def row(self, k: int) -> np.ndarray:
        return np.array([float(v) for v in self.rows[k].split()])


def test_every_bvh_file_is_listed():
    folder = SHARED_DATA / "bvh"
    if folder.exists():
        assert sorted(p.name for p in folder.glob("*.bvh")) == sorted(FILES)


@pytest.mark.parametrize("name", sorted(FILES))
def test_counts_and_duration(name):
    path = shared_file(f"bvh/{name}")
    joints, ends, channels, frames, frame_time = FILES[name]
    rig = bvh.load_rig(path)
    clip = bvh.load_clip(path)
    assert sum(not j.name.endswith("_end") for j in rig.joints) == joints
    assert sum(j.name.endswith("_end") for j in rig.joints) == ends
    assert rig.num_floats == channels and rig.num_quats == 0
    assert rig.mirror_mode is MirrorMode.MODEL_SPACE and rig.mirror_plane == "x"
    assert len(clip.float_tracks) == channels
    assert clip.float_tracks[0].times.shape == (frames,)
    assert clip.float_tracks[0].times[1] == pytest.approx(frame_time)
    assert clip.start == 0.0 and clip.end == pytest.approx((frames - 1) * frame_time)
    assert clip.wrap == "cycle"
    assert list(clip.float_names) == rig.float_names


@pytest.mark.parametrize("name", sorted(FILES))
def test_values_at_frames_and_midway(name):
    path = shared_file(f"bvh/{name}")
    ref = Independent(path)
    clip = bvh.load_clip(path)
    rig = bvh.load_rig(path)
    assert list(clip.float_names) == ref.channels
    assert ref.frames == len(ref.rows) == clip.float_tracks[0].times.shape[0]
    pack = FloatPack.build(clip.float_tracks)
    angle = np.array([f.kind is FloatKind.ANGLE for f in rig.floats])
    frames = [0, 1, ref.frames // 3, ref.frames // 2, ref.frames - 2, ref.frames - 1]
    at = pack.sample(np.array(frames) * ref.frame_time)
    for row, k in zip(at, frames):
        expected = ref.row(k)
        np.testing.assert_allclose(row[~angle], expected[~angle], atol=1e-9)
        np.testing.assert_allclose(wrap(row[angle] - np.radians(expected[angle])), 0.0, atol=1e-9)
    # midway between frames: the average, angles the short way
    for k in frames[:-1]:
        mid = pack.sample(np.array([(k + 0.5) * ref.frame_time]))[0]
        a, b = ref.row(k), ref.row(k + 1)
        np.testing.assert_allclose(mid[~angle], ((a + b) / 2)[~angle], atol=1e-9)
        ra, rb = np.radians(a[angle]), np.radians(b[angle])
        short = ra + wrap(rb - ra) / 2
        np.testing.assert_allclose(wrap(mid[angle] - short), 0.0, atol=1e-9)
    # held outside [0, duration]
    np.testing.assert_allclose(pack.sample(np.array([-1.0]))[0], pack.sample(np.array([0.0]))[0])
    np.testing.assert_allclose(pack.sample(np.array([clip.end + 3]))[0], pack.sample(np.array([clip.end]))[0])


def test_angle_tracks_are_unwrapped():
    clip = bvh.load_clip(shared_file("bvh/102_01.bvh"))   # a turn: large root yaw changes
    for track in clip.float_tracks:
        if ".r" in track.name:
            assert np.max(np.abs(np.diff(track.values))) <= np.pi


def test_mixed_rotation_orders():
    path = shared_file("bvh/131_01.bvh")
    rig = bvh.load_rig(path)
    text = path.read_bytes().decode("latin-1")
    declared = dict(re.findall(r"(?:ROOT|JOINT) (\S+)\s*\{\s*OFFSET[^\n]*\n\s*CHANNELS \d+((?: [XYZ]\w+)+)", text))
    orders = {}
    for name, channels in declared.items():
        order = "".join(w[0].lower() for w in channels.split() if w.endswith("rotation"))
        orders[name] = order
        joint = rig.joints[rig.joint_index(name)]
        assert joint.euler_order == order
        assert [rig.floats[i].name for i in joint.euler] == [f"{name}.r{a}" for a in order]
    assert sorted(set(orders.values())) == ["zxy", "zyx"]
    assert sum(o == "zxy" for o in orders.values()) == 12


def rot(axis: str, a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (3, 3))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    k = 3 - i - j
    m[..., k, k] = 1
    m[..., i, i] = c
    m[..., j, j] = c
    m[..., i, j] = -s
    m[..., j, i] = s
    return m


def quat_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


@pytest.mark.parametrize("name", ["131_01.bvh", "002_03.bvh"])
def test_quaternions_agree_with_euler_through_matrices(name):
    path = shared_file(f"bvh/{name}")
    rig_e, clip_e = bvh.load_rig(path), bvh.load_clip(path)
    rig_q = bvh.load_rig(path, quaternions=True)
    clip_q = bvh.load_clip(path, quaternions=True)
    assert clip_q.quat_names == tuple(rig_q.quat_names)
    assert all(f.kind is FloatKind.TRANSLATION for f in rig_q.floats)
    times = np.array([0.0, 0.25, 0.5, 0.75]) * clip_e.end
    times = np.round(times / clip_e.float_tracks[0].times[1]) * clip_e.float_tracks[0].times[1]
    floats = FloatPack.build(clip_e.float_tracks).sample(times)
    quats = QuatPack.build(clip_q.quat_tracks).sample(times)
    for slot, qname in enumerate(clip_q.quat_names):
        joint = rig_e.joints[rig_e.joint_index(qname)]
        m = np.broadcast_to(np.eye(3), (len(times), 3, 3))
        for axis, index in zip(joint.euler_order, joint.euler):
            m = m @ rot(axis, floats[:, index])
        np.testing.assert_allclose(quat_matrix(quats[:, slot]), m, atol=1e-9)
    assert rig_q.joints[rig_q.joint_index(clip_q.quat_names[0])].quat == 0


@pytest.mark.parametrize("name", ["102_01.bvh", "002_03.bvh"])
def test_forward_kinematics_euler_and_quaternion_rigs_agree(name):
    """End to end through graphrt's FK: both representations put every joint (End Sites
    included) at the same place; the rest pose puts each joint at its summed offsets."""
    path = shared_file(f"bvh/{name}")
    rig_e, rig_q = bvh.load_rig(path, scale=0.01), bvh.load_rig(path, scale=0.01, quaternions=True)
    clip_e, clip_q = bvh.load_clip(path, rig=rig_e, scale=0.01), bvh.load_clip(path, rig=rig_q, scale=0.01)
    times = np.array([0.0, 0.3, 0.77]) * clip_e.end
    step = clip_e.float_tracks[0].times[1]
    times = np.round(times / step) * step                     # at frames: Euler and slerp agree
    pe = rig_e.forward_kinematics(clip_e.evaluate(times))
    pq = rig_q.forward_kinematics(clip_q.evaluate(times))
    np.testing.assert_allclose(pe, pq, atol=1e-9)
    rest = rig_e.joint_positions(rig_e.rest_pose())[0]
    expected = np.zeros_like(rest)
    for j, joint in enumerate(rig_e.joints):
        expected[j] = np.array(joint.offset) + (expected[joint.parent] if joint.parent >= 0 else 0.0)
    np.testing.assert_allclose(rest, expected, atol=1e-12)


def test_clip_follows_rig_representation_and_binds():
    path = shared_file("bvh/02_01.bvh")
    rig = bvh.load_rig(path, quaternions=True)
    clip = bvh.load_clip(path, rig=rig)
    assert len(clip.quat_tracks) == 31 and len(clip.float_tracks) == 3
    assert list(clip.float_names) == rig.float_names and list(clip.quat_names) == rig.quat_names
    other = bvh.load_rig(shared_file("bvh/002_03.bvh"))
    with pytest.raises(FormatError) as info:
        bvh.load_clip(path, rig=other)
    assert info.value.errors[0].code == "clip-channel"


def test_scale_and_end_sites():
    path = shared_file("bvh/002_03.bvh")
    ref = Independent(path)
    rig1, rig = bvh.load_rig(path), bvh.load_rig(path, scale=0.01)
    for a, b in zip(rig1.joints, rig.joints):
        np.testing.assert_allclose(np.array(b.offset), np.array(a.offset) * 0.01)
    hip = rig.joints[rig.joint_index("CC_Base_Hip")]
    assert hip.offset == pytest.approx((0.0, 0.0, 1.05214241))
    clip = bvh.load_clip(path, scale=0.01)
    tz = clip.float_names.index("RL_BoneRoot.tz")
    np.testing.assert_allclose(clip.float_tracks[tz].values[-1], ref.row(ref.frames - 1)[tz] * 0.01)
    ends = [j for j in rig.joints if j.name.endswith("_end")]
    assert all(j.translation == (-1, -1, -1) and j.euler == () and j.quat == -1 for j in ends)
    assert all(not rig.joints[j.parent].name.endswith("_end") for j in ends)


def test_describe():
    text = bvh.describe(shared_file("bvh/131_01.bvh"))
    assert "994" in text and "zxy x12" in text and "Hips" in text
    assert "mirror: 15 left/right pairs, 8 unpaired" in text and "mirror-rest-asymmetric" not in text


def test_describe_warns_of_an_asymmetric_rest_pose():
    """002_03's face carries its bind orientation in its channels: describe says where."""
    text = bvh.describe(shared_file("bvh/002_03.bvh"))
    assert "mirror: 61 left/right pairs, 20 unpaired" in text
    assert "warning[mirror-rest-asymmetric]" in text and "below 'CC_Base_FacialBone'" in text


# -- bad input -----------------------------------------------------------------------------
SMALL = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 1 2 10 20 170 0 0 0
0 1 2 10 20 -170 0 0 0
1 1 2 10 20 -150 5 0 0
"""


def write(tmp_path: Path, text: str, name: str = "small.bvh", newline: str = "\n") -> Path:
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode())
    return path


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_small_file_any_line_end(tmp_path, newline):
    clip = bvh.load_clip(write(tmp_path, SMALL, newline=newline))
    assert clip.end == 1.0
    rz = clip.float_names.index("Hips.rz")
    ry = clip.float_names.index("Hips.ry")
    values = FloatPack.build(clip.float_tracks).sample(np.array([0.25, 1.0]))
    # 170° -> -170° is 20° the short way: midway is 180°
    assert abs(wrap(values[0, ry] - np.pi)) < 1e-12
    assert values[0, rz] == pytest.approx(np.radians(10))
    assert abs(wrap(values[1, ry] - np.radians(-150))) < 1e-12


@pytest.mark.parametrize("edit, code, line", [
    (("Frames: 3", "Frames: 4"), "bvh-count", None),
    (("1 1 2 10 20 -150 5 0 0", "1 1 2 10 20 -150 5 0"), "bvh-count", 21),
    (("0 1 2 10 20 -170", "0 1 x 10 20 -170"), "bvh-number", 20),
    (("0 1 2 10 20 -170", "0 1 nan 10 20 -170"), "bvh-number", 20),
    (("0 1 2 10 20 -170", "0 1 inf 10 20 -170"), "bvh-number", 20),
    (("OFFSET 0 1 0\n    CHANNELS", "OFFSET 0 one 0\n    CHANNELS"), "bvh-number", 8),
    (("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"), "bvh-syntax", 9),
    (("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"), "bvh-count", 10),
    (("Frame Time: 0.5", "Frame Time: 0"), "bvh-number", 18),
    (("Frame Time: 0.5", "Time: 0.5"), "bvh-syntax", 18),
    (("JOINT Chest", "JOINT Hips"), "bvh-syntax", 6),
    (("End Site", "End Zone"), "bvh-syntax", 10),
])
def test_bad_small_files(tmp_path, edit, code, line):
    path = write(tmp_path, SMALL.replace(*edit, 1))
    with pytest.raises(FormatError) as info:
        bvh.load_clip(path)
    diag = info.value.errors[0]
    assert diag.code == code, diag.format()
    assert diag.file == str(path)
    if line is not None:
        assert diag.line == line, diag.format()


def test_end_site_names_stay_unique(tmp_path):
    text = SMALL.replace("JOINT Chest", "JOINT Hips_end").replace("    End Site", "    End Site", 1)
    text = text.replace("  }\n}\nMOTION", "  }\n  End Site\n  {\n    OFFSET 0 0 1\n  }\n}\nMOTION")
    rig = bvh.load_rig(write(tmp_path, text))
    assert rig.joint_names == ["Hips", "Hips_end", "Hips_end_end", "Hips_end_end_end"]
    assert [j.parent for j in rig.joints] == [-1, 0, 1, 0]


def test_unknown_option_and_missing_file(tmp_path):
    with pytest.raises(TypeError, match="quaternion"):
        bvh.load_rig(write(tmp_path, SMALL), quaternion=True)
    with pytest.raises(FormatError) as info:
        bvh.load_clip(tmp_path / "absent.bvh")
    assert info.value.errors[0].code == "bvh-io"
    with pytest.raises(FormatError):
        bvh.load_clip(write(tmp_path, SMALL), animation="Walk")


@pytest.mark.parametrize("name", sorted(FILES))
def test_truncated_and_corrupted_real_files(tmp_path, name):
    data = shared_file(f"bvh/{name}").read_bytes()
    motion = data.index(b"MOTION")
    cuts = [5, len(data) // 50, motion // 2, motion - 3, motion + 10, motion + 40,
            (motion + len(data)) // 2, len(data) - 30]
    for cut in cuts:
        path = tmp_path / f"cut{cut}.bvh"
        path.write_bytes(data[:cut])
        with pytest.raises(FormatError) as info:
            bvh.load_clip(path)
        assert info.value.errors[0].code.startswith("bvh-"), (cut, info.value)
        assert info.value.errors[0].line > 0
    # a value in the middle of the motion replaced by text, then by NaN
    middle = data.index(b" ", (motion + len(data)) // 2) + 1
    end = data.index(b" ", middle)
    for junk in (b"abc", b"nan", b"1e999"):
        path = tmp_path / "junk.bvh"
        path.write_bytes(data[:middle] + junk + data[end:])
        with pytest.raises(FormatError) as info:
            bvh.load_clip(path)
        diag = info.value.errors[0]
        assert diag.code == "bvh-number"
        assert diag.line == data[:middle].replace(b"\r\n", b"\n").replace(b"\r", b"\n").count(b"\n") + 1
