"""The reference crowd: a 64-joint skeleton and its clips, authored procedurally and
written as a glTF file, plus the graph document that drives it (docs/performance.md).

Clips are 1 s loops with LINEAR quaternion tracks at 30 keys/s (31 keys: glTF-style
samplers) on every joint and a root translation track, as in the performance issue.
Motions are sines: cheap to author, smooth, and different per clip so blends do real
work.

The graph (`write_reference_graph`): a state machine ``idle ⇄ locomotion ⇄ jump`` with
fades; locomotion is a synced 1D blend space over idle/walk/run by `speed` with an
additive lean (`add_scale` by `turn`); on top of the machine an upper-body `combine`
takes the arms, spine and head from a 2D aim blend space (a 3×3 grid of aim clips by
`aim_x`, `aim_y`); the mover moves by the blended clip velocity, turns by `turn` and
launches jumps.

Two choices, and why:

- **Inline rig.** The glTF loader gives every joint translation *and* scale floats
  (J.tx … J.sz: 384 floats for 64 joints) because a glTF node may animate them. This
  rig animates only rotations and the root's translation, so the document declares an
  inline rig of 64 quaternion slots plus ``hips.tx/ty/tz`` (10 floats with the mover
  extras): the pose is 266 numbers instead of 647 and every blend, fade snapshot and
  copy touches 2.4× less memory. The clips still come from the glTF file; they bind
  to the inline rig by channel name.
- **The lean is authored as a delta** (identity-relative rotations, zero root
  translation) and played as a looping clip into `add_scale`. A runtime `subtract`
  would sample a second clip (or a reference pose) and run a quaternion product per
  joint every frame to recompute something constant: precomputing the delta is the
  lecture's "precomputed body-turn blender" and what engines do on import.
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


# -- the graph document ---------------------------------------------------------------------

GRAPH_FILE = "crowd.yaml"
ASSET_FILE = "crowd.gltf"
UPPER_BODY = "spine_02/**"
"""The combine's upper-body mask: spine_02 and everything below it (chest, neck, head,
clavicles, arms, hands)."""

CLIP_VELOCITY = {"idle": 0.0, "walk": 1.4, "run": 3.5}
PARAMETERS = {
    "speed": (0.0, 0.0, 3.5, "wanted speed, m/s (the locomotion blend space's axis)"),
    "turn": (0.0, -1.0, 1.0, "turn rate, rad/s, and lean amount; + turns left"),
    "aim_x": (0.0, -1.0, 1.0, "aim left (-1) to right (+1)"),
    "aim_y": (0.0, -1.0, 1.0, "aim down (-1) to up (+1)"),
}
EVENTS = ("JUMP",)


def _rig_yaml() -> list[str]:
    lines = ["rig:", "  name: crowd64", "  joints:"]
    for name, parent, offset in _skeleton():
        off = ", ".join(f"{v:g}" for v in offset)
        if parent is None:
            lines.append(f"    {name}: {{offset: [{off}], channels: [tx, ty, tz, quat]}}")
        else:
            lines.append(f"    {name}: {{parent: {parent}, offset: [{off}], channels: [quat]}}")
    lines += ["  masks:", f"    upper: ['{UPPER_BODY}']"]
    return lines


def reference_document(spare_states: int = 0) -> str:
    """The reference crowd graph as YAML text (it names `crowd.gltf` beside it).

    `spare_states` adds that many states to the machine that nothing ever enters (each a
    whole locomotion graph, left on JUMP): the same frame with more *declared* nodes,
    to check that cost follows the active nodes (docs/performance.md)."""
    out = [
        "# The reference crowd graph of `graphrt bench` (docs/performance.md), generated by",
        "# graphrt/bench/reference.py: edit that file, not this one. (No schema modeline: the",
        "# file is written to a temporary folder, where no relative schema path resolves.)",
        "graphrt: 1",
        "name: crowd",
        "description: idle/locomotion/jump machine, synced gait, additive lean, upper-body aim, mover.",
    ]
    out += _rig_yaml()
    out.append("clips:")
    for name in ("idle", "walk", "run"):
        out.append(f"  {name}: {{source: {ASSET_FILE}, animation: {name}, velocity: {CLIP_VELOCITY[name]}, "
                   f"sync: {{offset: 0.0}}}}")
    out.append(f"  lean: {{source: {ASSET_FILE}, animation: lean}}")
    out.append(f"  jump: {{source: {ASSET_FILE}, animation: jump}}")
    for ax in range(3):
        for ay in range(3):
            out.append(f"  aim_{ax}{ay}: {{source: {ASSET_FILE}, animation: aim_{ax}{ay}}}")
    out.append("parameters:")
    for name, (default, lo, hi, text) in PARAMETERS.items():
        out.append(f"  {name}: {{type: float, default: {default}, min: {lo}, max: {hi}, "
                   f"description: \"{text}\"}}")
    out.append(f"events: [{', '.join(EVENTS)}]")
    out += [
        "nodes:",
        "  body: {type: state_machine, machine: body}",
    ]
    for ax in range(3):
        for ay in range(3):
            out.append(f"  aim_{ax}{ay}_p: {{type: clip, clip: aim_{ax}{ay}}}")
    out += [
        "  aim:",
        "    type: blendspace",
        "    x: aim_x",
        "    y: aim_y",
        "    samples:",
    ]
    for ax in range(3):
        for ay in range(3):
            out.append(f"      - {{at: [{ax - 1}, {ay - 1}], input: aim_{ax}{ay}_p}}")
    out += [
        "  aimed:",
        "    type: combine",
        "    base: body",
        "    parts: [{input: aim, mask: upper}]",
        "output: aimed",
        "graphs:",
        "  locomotion:",
        "    description: idle/walk/run in phase by speed, leaning by turn.",
        "    nodes:",
        "      idle_p: {type: clip, clip: idle}",
        "      walk_p: {type: clip, clip: walk}",
        "      run_p: {type: clip, clip: run}",
        "      gait:",
        "        type: blendspace",
        "        x: speed",
        "        sync: true",
        "        samples:",
        f"          - {{at: [{CLIP_VELOCITY['idle']}], input: idle_p}}",
        f"          - {{at: [{CLIP_VELOCITY['walk']}], input: walk_p}}",
        f"          - {{at: [{CLIP_VELOCITY['run']}], input: run_p}}",
        "      lean_p: {type: clip, clip: lean}",
        "      leaning: {type: add_scale, base: gait, delta: lean_p, f: turn}",
        "    output: leaning",
        "machines:",
        "  body:",
        "    initial: idle",
        "    states:",
        "      idle: {clip: idle}",
        "      locomotion: {graph: locomotion}",
        "      jump: {clip: jump, end: event, on_enter: {launch: 3.0}}",
        *(f"      spare_{i}: {{graph: locomotion}}" for i in range(spare_states)),
        "    transitions:",
        *(f"      - {{from: spare_{i}, on: JUMP, to: idle}}" for i in range(spare_states)),
        "      - {from: idle, when: \"speed > 0.2\", to: locomotion, fade: 0.25}",
        "      - {from: locomotion, when: \"speed < 0.1\", to: idle, fade: 0.3}",
        "      - {from: locomotion, on: JUMP, to: jump, fade: 0.1}",
        "      - {from: jump, on: END, to: locomotion, fade: 0.2}",
        "mover:",
        "  turn_rate: turn",
        "  acceleration: 4.0",
        "  deceleration: 6.0",
        "  max_turn_rate: 1.0",
        "  gravity: 9.81",
    ]
    return "\n".join(out) + "\n"


def write_reference_graph(folder: str | Path, seed: int = 7, spare_states: int = 0) -> Path:
    """Write the assets (`crowd.gltf`) and the graph (`crowd.yaml`, or
    `crowd_spare<K>.yaml` with `spare_states`) into `folder`; returns the graph's path
    (validate it with ``graphrt validate``)."""
    folder = Path(folder)
    write_reference_assets(folder, seed=seed)
    path = folder / (GRAPH_FILE if not spare_states else f"crowd_spare{spare_states}.yaml")
    path.write_text(reference_document(spare_states), encoding="utf-8")
    return path
