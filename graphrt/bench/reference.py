"""The reference crowd: a 64-joint skeleton and its clips, authored procedurally and
written as a glTF file, plus the graph document that drives it.

Clips are 1 s loops with LINEAR quaternion tracks at 30 keys/s (31 keys: glTF-style
samplers) on every joint and a root translation track, as in the performance issue.
Motions are sums of sines: cheap to author, smooth, and different per clip so blends
do real work.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from graphrt.formats.gltf_writer import GltfAnimation, GltfNode, GltfTrack, write_gltf

KEYS_PER_SECOND = 30

# (name, parent name, offset) — 64 joints, y up, +z forward, metres.
def _skeleton() -> list[tuple[str, str | None, tuple[float, float, float]]]:
    j: list[tuple[str, str | None, tuple[float, float, float]]] = [
        ("hips", None, (0.0, 0.95, 0.0)),
        ("spine_01", "hips", (0.0, 0.10, 0.0)),
        ("spine_02", "spine_01", (0.0, 0.12, 0.0)),
        ("spine_03", "spine_02", (0.0, 0.12, 0.0)),
        ("chest", "spine_03", (0.0, 0.10, 0.0)),
        ("neck", "chest", (0.0, 0.12, 0.0)),
        ("head", "neck", (0.0, 0.10, 0.0)),
        ("jaw", "head", (0.0, 0.02, 0.06)),
        ("eye_l", "head", (0.03, 0.07, 0.08)),
        ("eye_r", "head", (-0.03, 0.07, 0.08)),
    ]
    for side, sx in (("l", 1.0), ("r", -1.0)):
        j += [
            (f"clavicle_{side}", "chest", (sx * 0.04, 0.08, 0.0)),
            (f"upperarm_{side}", f"clavicle_{side}", (sx * 0.14, 0.0, 0.0)),
            (f"upperarm_twist_{side}", f"upperarm_{side}", (sx * 0.14, 0.0, 0.0)),
            (f"forearm_{side}", f"upperarm_{side}", (sx * 0.28, 0.0, 0.0)),
            (f"forearm_twist_{side}", f"forearm_{side}", (sx * 0.12, 0.0, 0.0)),
            (f"hand_{side}", f"forearm_{side}", (sx * 0.25, 0.0, 0.0)),
        ]
        for finger, dz in (("thumb", 0.03), ("index", 0.02), ("middle", 0.0), ("ring", -0.02), ("pinky", -0.04)):
            parent = f"hand_{side}"
            for k in (1, 2, 3):
                name = f"{finger}_0{k}_{side}"
                j.append((name, parent, (sx * (0.05 if k == 1 else 0.03), 0.0, dz if k == 1 else 0.0)))
                parent = name
        j += [
            (f"thigh_{side}", "hips", (sx * 0.10, -0.05, 0.0)),
            (f"thigh_twist_{side}", f"thigh_{side}", (0.0, -0.20, 0.0)),
            (f"calf_{side}", f"thigh_{side}", (0.0, -0.42, 0.0)),
            (f"calf_twist_{side}", f"calf_{side}", (0.0, -0.20, 0.0)),
            (f"foot_{side}", f"calf_{side}", (0.0, -0.40, 0.0)),
            (f"toe_{side}", f"foot_{side}", (0.0, -0.05, 0.12)),
        ]
    assert len(j) == 64, len(j)
    return j


def _axis_angle_quats(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(J, 3) unit axes and (K, J) angles -> (K, J, 4) quaternions (w, x, y, z)."""
    half = 0.5 * angles[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axes[None, :, :]], axis=-1)


def _clip(name: str, joints: int, amplitude: float, frequency: float, travel: float,
          rng: np.random.Generator, bob: float = 0.0, height: float = 0.95) -> GltfAnimation:
    times = np.arange(KEYS_PER_SECOND + 1) / KEYS_PER_SECOND  # 0..1 s, 31 keys
    axes = rng.normal(size=(joints, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    phase = rng.uniform(0, 2 * np.pi, size=joints)
    angles = amplitude * np.sin(2 * np.pi * frequency * times[:, None] + phase[None, :])
    quats = _axis_angle_quats(axes, angles)
    tracks = [GltfTrack(node=i, path="rotation", times=times, values=quats[:, i]) for i in range(joints)]
    root = np.zeros((len(times), 3))
    root[:, 1] = height + bob * np.sin(4 * np.pi * times)
    root[:, 2] = travel * times
    tracks.insert(0, GltfTrack(node=0, path="translation", times=times, values=root))
    return GltfAnimation(name=name, tracks=tracks)


def write_reference_assets(folder: str | Path, seed: int = 7) -> Path:
    """Write `crowd.gltf` (skeleton + idle/walk/run/lean/jump/aim clips) into `folder`."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    skel = _skeleton()
    index = {name: i for i, (name, _, _) in enumerate(skel)}
    nodes = [GltfNode(name=n, parent=-1 if p is None else index[p], translation=o) for n, p, o in skel]
    rng = np.random.default_rng(seed)
    J = len(nodes)
    anims = [
        _clip("idle", J, 0.03, 1.0, 0.0, rng, bob=0.005),
        _clip("walk", J, 0.35, 1.0, 0.0, rng, bob=0.02),
        _clip("run", J, 0.60, 1.0, 0.0, rng, bob=0.04),
        _clip("lean", J, 0.10, 1.0, 0.0, rng, height=0.0),  # an additive delta: no root offset
        _clip("jump", J, 0.40, 0.5, 0.0, rng, bob=0.10),
    ]
    for ax in (-1, 0, 1):
        for ay in (-1, 0, 1):
            anims.append(_clip(f"aim_{ax + 1}{ay + 1}", J, 0.15, 0.5, 0.0, rng))
    return write_gltf(folder / "crowd.gltf", nodes, anims)
