"""Stick figures of poses: front and side views of a batch of poses, side by side.

    from graphrt.viz.pose import draw_poses
    draw_poses(rig, clip.evaluate(times), "walk.png", titles=[f"{t:.2f}s" for t in times])

Joints come from the rig's forward kinematics (`Rig.joint_positions`); each bone is a
line from a joint to its child, leaf joints with a box (CSE169 `boxmin`/`boxmax`) get a
line to the far end of their box (hands, toes) and a joint named `head` a circle around
its box. Left-side bones (`_l`, `Left…`) are blue, right-side ones red, so a mirror or
a swapped leg shows at a glance. Views are orthographic, y up: `front` looks at the
character's face (its left, +x, on the picture's right), `side` looks at its right
side (+z, forward, to the right), `top` looks down (+x right, +z up).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..pose import Pose
from ..rig import Rig
from ._mpl import pyplot

VIEWS: dict[str, tuple[int, int]] = {"front": (0, 1), "side": (2, 1), "top": (0, 2)}
LEFT, RIGHT, CENTRE = "#1f5fbf", "#c8322d", "#222222"


def side_of(name: str) -> str:
    """'l', 'r' or '' from a joint name (`hip_l`, `LeftUpLeg`, `l_hip`, `mixamorig:LeftArm`)."""
    low = name.lower()
    if re.search(r"(^|[_.\-:])l($|[_.\-])", low) or re.search(r"(^|[:_])left", low):
        return "l"
    if re.search(r"(^|[_.\-:])r($|[_.\-])", low) or re.search(r"(^|[:_])right", low):
        return "r"
    return ""


@dataclass(frozen=True)
class Skeleton2D:
    """What a picture needs, projected: bone segments and head circles per pose."""

    segments: np.ndarray       # (B, S, 2, 3) world endpoints
    colours: list[str]         # (S,)
    heads: np.ndarray          # (B, H, 3) centres
    head_radius: np.ndarray    # (H,)


def skeleton(rig: Rig, pose: Pose, world: np.ndarray | None = None) -> Skeleton2D:
    """Bone segments of every pose in the batch, in world space.

    `world` optionally places each pose (B, 4, 4), e.g. the mover matrices of a run."""
    mats = rig.forward_kinematics(pose)                       # (B, J, 4, 4)
    if world is not None:
        mats = np.einsum("bij,bkjl->bkil", world, mats)
    pos = mats[..., :3, 3]
    segs: list[np.ndarray] = []
    colours: list[str] = []
    heads: list[np.ndarray] = []
    radii: list[float] = []
    children = {j.parent for j in rig.joints}
    for i, joint in enumerate(rig.joints):
        colour = {"l": LEFT, "r": RIGHT}.get(side_of(joint.name), CENTRE)
        if joint.parent >= 0:
            segs.append(np.stack([pos[:, joint.parent], pos[:, i]], axis=1))
            colours.append(colour)
        has_box = joint.boxmin is not None and joint.boxmax is not None
        if has_box and "head" in joint.name.lower() and i not in children:
            lo, hi = np.array(joint.boxmin), np.array(joint.boxmax)
            centre = np.append((lo + hi) / 2, 1.0)
            heads.append(np.einsum("bij,j->bi", mats[:, i], centre)[:, :3])
            radii.append(float(np.max(hi - lo)) / 2)
        elif has_box and i not in children:
            lo, hi = np.array(joint.boxmin), np.array(joint.boxmax)
            centre = (lo + hi) / 2
            tip = np.append(2 * centre * (np.abs(centre) >= 0.5 * np.max(np.abs(centre))), 1.0)
            end = np.einsum("bij,j->bi", mats[:, i], tip)[:, :3]
            segs.append(np.stack([pos[:, i], end], axis=1))
            colours.append(colour)
    b = pose.batch
    return Skeleton2D(np.stack(segs, axis=1) if segs else np.zeros((b, 0, 2, 3)), colours,
                      np.stack(heads, axis=1) if heads else np.zeros((b, 0, 3)), np.array(radii))


def draw_poses(rig: Rig, pose: Pose, path: str | Path, *, views: Sequence[str] = ("front", "side"),
               titles: Sequence[str] | None = None, world: np.ndarray | None = None,
               ground: float | None = 0.0, panel_size: float = 1.6, dpi: int = 80,
               title: str | None = None) -> Path:
    """Write a picture of every pose in the batch (columns) in each view (rows).

    All panels share one scale so that heights compare; with `world` (B, 4, 4) each
    pose is placed where its mover put it (each panel still centred on its figure)."""
    for v in views:
        if v not in VIEWS:
            raise ValueError(f"unknown view {v!r}; choose from {', '.join(VIEWS)}")
    plt = pyplot()
    sk = skeleton(rig, pose, world)
    b = pose.batch
    rim = sk.head_radius[None, :, None] * 0.8
    pts = np.concatenate([sk.segments.reshape(b, -1, 3), sk.heads + rim, sk.heads - rim], axis=1)
    fig, axes = plt.subplots(len(views), b, figsize=(panel_size * b, panel_size * len(views) * 1.15),
                             squeeze=False, dpi=dpi)
    for r, view in enumerate(views):
        h_axis, v_axis = VIEWS[view]
        span_h = np.ptp(pts[..., h_axis], axis=1).max()
        span_v = np.ptp(pts[..., v_axis], axis=1).max()
        half = 0.55 * max(span_h, span_v, 0.1)
        # one vertical centre per row (heights compare), a horizontal one per panel
        centre_v = 0.5 * (pts[..., v_axis].min() + pts[..., v_axis].max())
        if view != "top":
            half = max(half, 0.55 * np.ptp(pts[..., v_axis]))
        for c in range(b):
            ax = axes[r, c]
            centre_h = 0.5 * (pts[c, :, h_axis].min() + pts[c, :, h_axis].max())
            if view == "top":
                centre_v = 0.5 * (pts[c, :, v_axis].min() + pts[c, :, v_axis].max())
            if view != "top" and ground is not None:
                ax.axhline(ground, color="#8a8a8a", lw=0.8, zorder=0)
            for s, colour in enumerate(sk.colours):
                seg = sk.segments[c, s]
                ax.plot(seg[:, h_axis], seg[:, v_axis], color=colour, lw=1.6, solid_capstyle="round")
            for k, radius in enumerate(sk.head_radius):
                centre = sk.heads[c, k]
                ax.add_patch(plt.Circle((centre[h_axis], centre[v_axis]), radius * 0.75,
                                        fill=False, color=CENTRE, lw=1.4))
            ax.set_xlim(centre_h - half, centre_h + half)
            ax.set_ylim(centre_v - half, centre_v + half)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for spine in ax.spines.values():
                spine.set_visible(False)
            if r == 0 and titles is not None:
                ax.set_title(titles[c], fontsize=8)
            if c == 0:
                ax.set_ylabel(view, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    # leave the suptitle a strip of its own above the panels' titles
    fig.tight_layout(pad=0.3, rect=(0, 0, 1, 1 - 0.22 / fig.get_figheight()) if title else None)
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def draw_clip_frames(rig: Rig, clip, path: str | Path, *, frames: int = 6, start: float | None = None,
                     end: float | None = None, views: Sequence[str] = ("front", "side"), **kwargs) -> Path:
    """Stick figures of `frames` evenly spaced times of a clip, first and last included
    (its range by default)."""
    if frames < 1:
        raise ValueError("frames must be at least 1")
    t0 = clip.start if start is None else start
    t1 = clip.end if end is None else end
    times = t0 + (t1 - t0) * np.arange(frames) / max(frames - 1, 1)
    pose = clip.evaluate(times)
    titles = [f"{t:.2f} s" for t in times]
    return draw_poses(rig, pose, path, views=views, titles=titles,
                      title=kwargs.pop("title", clip.name), **kwargs)


def run_frames(graph, path: str | Path, *, duration: float, fps: float = 60.0, sets=None, events=(),
               frames: int = 6, views: Sequence[str] = ("front", "side"), **kwargs) -> Path:
    """Run one instance of a loaded graph (`graphrt.load`) and draw `frames` evenly
    spaced updates, each placed by its mover matrix (so a jump rises, a walk advances).

    `events` are (time, name), sent before the first update that starts at or after
    time − 1e-9, as `graphrt run --event` does."""
    if frames < 1:
        raise ValueError("frames must be at least 1")
    if not fps > 0:
        raise ValueError("fps must be positive")
    crowd = graph.instantiate(1)
    for name, value in (sets or {}).items():
        crowd.set(name, value)
    dt = 1.0 / fps
    total = max(int(round(duration * fps)), 1)
    wanted = set(np.round(np.linspace(total / frames, total, frames)).astype(int).tolist())
    pending = sorted(events, key=lambda e: e[0])
    floats, quats, movers, titles = [], [], [], []
    k = 0
    for i in range(total):
        while k < len(pending) and pending[k][0] - 1e-9 <= i * dt:
            crowd.send(pending[k][1])
            k += 1
        frame = crowd.update(dt)
        if i + 1 in wanted:
            floats.append(np.asarray(frame.pose.floats[0], dtype=np.float64).copy())
            quats.append(np.asarray(frame.pose.quats[0], dtype=np.float64).copy())
            movers.append(np.asarray(frame.mover[0], dtype=np.float64).copy())
            label = f"{(i + 1) * dt:.2f} s"
            for machine in getattr(graph, "machine_index", {}) or {}:
                if "/" not in machine:          # nested machines show in the path ("air/float")
                    label += f"\n{np.asarray(crowd.state(machine))[0]}"
            titles.append(label)
    pose = Pose(np.stack(floats), np.stack(quats))
    return draw_poses(graph.rig, pose, path, views=views, titles=titles, world=np.stack(movers),
                      title=kwargs.pop("title", f"{getattr(graph, 'name', '')}"), **kwargs)
