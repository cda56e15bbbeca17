"""Plots over time (matplotlib): a clip's channel curves, or a run of a graph.

    from graphrt.viz.plot import plot_clip, plot_run
    plot_clip(graphrt.load_clip("graphs/clips/walk.anim", rig=rig), "walk.png", duration=2.1)
    plot_run("graphs/complex_jump.yaml", "jump.png", duration=3,
             events=[(0.2, "JUMP_PRESS"), (0.9, "JUMP_RELEASE")])

`plot_clip` draws every channel that moves (constant ones are listed, not drawn),
grouped in panels: translations, then the angles of each body part (centre, left,
right — by the joints' `_l`/`_r` names), and quaternion components when the clip has
rotation slots. Key times are dots; the clip's range is shaded, so looping and
extrapolation outside it show.

`plot_run` steps a graph (`graphrt.load`, `instantiate(1)`, `update`) and draws the
parameters, the active state of each machine as a timeline, the mover's position
and height, the weight of each state (rebuilt from the trace and the fades; node
weights too when the runtime reports them) and the events of each frame as marks.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..clip import Clip
from ._mpl import pyplot
from .pose import side_of

PANEL_LIMIT = 8                       # curves per panel
PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22"]


# -- clips ----------------------------------------------------------------------------------------

def _channel_groups(names: Sequence[str], moving: np.ndarray) -> list[tuple[str, list[int]]]:
    """Panels of channel indices: translations, then angles by side, at most PANEL_LIMIT each.
    Unnamed channels (an `.anim` without its rig: `channel0` …) have no joint and no side,
    so they go in panels by index, "channels 0–7"."""
    if names and not any("." in n for n in names):
        idx = [i for i in range(len(names)) if moving[i]]
        return [(f"channels {part[0]}–{part[-1]}" if len(part) > 1 else f"channel {part[0]}", part)
                for part in (idx[k:k + PANEL_LIMIT] for k in range(0, len(idx), PANEL_LIMIT))]
    trans = [i for i, n in enumerate(names) if moving[i] and n.rsplit(".", 1)[-1] in ("tx", "ty", "tz")]
    groups: list[tuple[str, list[int]]] = []
    if trans:
        groups.append(("translations (m)", trans))
    for side, title in (("", "centre"), ("l", "left"), ("r", "right")):
        idx = [i for i, n in enumerate(names) if moving[i] and i not in trans
               and side_of(n.rsplit(".", 1)[0]) == side]
        for k in range(0, len(idx), PANEL_LIMIT):
            part = idx[k:k + PANEL_LIMIT]
            suffix = f" {k // PANEL_LIMIT + 1}" if len(idx) > PANEL_LIMIT else ""
            groups.append((f"{title}{suffix}", part))
    return groups


def plot_clip(clip: Clip, path: str | os.PathLike, *, duration: float | None = None, start: float | None = None,
              channels: Sequence[str] | None = None, samples: int = 400, title: str | None = None,
              dpi: int = 80) -> Path:
    """Channel curves of `clip` from `start` (default: its start) over `duration`
    (default: its range, or two cycles of a looping `.anim`). `channels` picks channel
    names (globs allowed); by default every channel that changes is drawn."""
    from fnmatch import fnmatchcase
    plt = pyplot()
    t0 = clip.start if start is None else start
    span = duration if duration is not None else max(clip.duration, 1e-3) * (2 if clip.wrap != "cycle" and
                                                                              _loops(clip) else 1)
    times = t0 + np.linspace(0.0, span, samples)
    pose = clip.evaluate(times)
    floats = pose.floats
    names = list(clip.float_names)
    if channels is not None:
        keep = np.array([any(fnmatchcase(n, pat) for pat in channels) for n in names], dtype=bool)
    else:
        keep = np.ptp(floats, axis=0) > 1e-9 if floats.size else np.zeros(0, dtype=bool)
    groups = _channel_groups(names, keep)
    quat_moving = [k for k in range(pose.quats.shape[1]) if np.ptp(pose.quats[:, k], axis=0).max() > 1e-9]
    if quat_moving:
        for k in range(0, len(quat_moving), 2):
            groups.append((f"rotation slots {k // 2 + 1}", [-1 - q for q in quat_moving[k:k + 2]]))
    if not groups:
        groups = [("(no channel changes)", [])]
    fig, axes = plt.subplots(len(groups), 1, figsize=(8.5, 1.9 * len(groups) + 0.5), sharex=True,
                             squeeze=False, dpi=dpi)
    key_times = _key_times(clip)
    for ax, (label, idx) in zip(axes[:, 0], groups):
        ax.axvspan(clip.start, clip.end, color="#f2f4f7", zorder=0)
        for c, i in enumerate(idx):
            colour = PALETTE[c % len(PALETTE)]
            if i >= 0:
                ax.plot(times, floats[:, i], color=colour, lw=1.2, label=names[i])
                kt = key_times.get(names[i])
                if kt is not None and len(kt) > 1:
                    inside = kt[(kt >= times[0]) & (kt <= times[-1])]
                    if inside.size:
                        ax.plot(inside, clip.evaluate(inside).floats[:, i], "o", ms=2.5, color=colour)
            else:
                q = -1 - i
                for comp, ls in zip("wxyz", ("-", "--", "-.", ":")):
                    ax.plot(times, pose.quats[:, q, "wxyz".index(comp)], color=colour, ls=ls, lw=1.1,
                            label=f"{clip.quat_names[q]}.{comp}")
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        if idx:
            ax.legend(fontsize=6.5, ncol=4, loc="upper right", frameon=False)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("clip time (s); shaded: the clip's range", fontsize=8)
    drawn = int(np.count_nonzero(keep))
    what = f"{drawn} of {len(names)} floats" if channels is not None else \
        f"{len(names)} floats ({len(names) - drawn} constant, not drawn)"
    fig.suptitle(title or f"{clip.name}: {what}"
                 + (f", {pose.quats.shape[1]} rotation slots" if pose.quats.shape[1] else ""), fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _loops(clip: Clip) -> bool:
    from ..clip import Extrapolation
    return any(t.extrap_out in (Extrapolation.CYCLE, Extrapolation.CYCLE_OFFSET) for t in clip.float_tracks)


def _key_times(clip: Clip) -> dict[str, np.ndarray]:
    return {t.name: np.asarray(t.times, dtype=float) for t in clip.float_tracks}


# -- runs -------------------------------------------------------------------------------------------

@dataclass
class RunRecord:
    """What `record_run` saw, one row per update (time[i] = (i + 1) · dt)."""

    time: np.ndarray
    parameters: dict[str, np.ndarray]
    states: dict[str, list[str]]                   # machine path -> active state per frame
    mover: np.ndarray                              # (F, 3) position
    events: list[list[str]]                        # names sent in each frame
    weights: dict[str, np.ndarray] = field(default_factory=dict)   # "main/stand" -> (F,) state weights


def record_run(graph: Any, *, duration: float, fps: float = 60.0, sets: Mapping[str, float] | None = None,
               events: Sequence[tuple[float, str]] = ()) -> RunRecord:
    """Step one instance of a loaded graph for `duration` seconds and record it.

    `events` are (time, name): each is sent before the first update that starts at or
    after time − 1e-9 (the design's rule for `--event`)."""
    if not fps > 0:
        raise ValueError("fps must be positive")
    crowd = graph.instantiate(1)
    for name, value in (sets or {}).items():
        crowd.set(name, value)
    dt = 1.0 / fps
    frames = int(round(duration * fps))
    pending = sorted(events, key=lambda e: e[0])
    # top-level machines only: their state paths already name the nested states ("air/float")
    machines = [p for p in (getattr(graph, "machine_index", {}) or {}) if "/" not in p]
    param_names = [n for n in getattr(graph.parameters, "names", ())]
    rec = RunRecord(np.zeros(frames), {n: np.zeros(frames) for n in param_names},
                    {m: [] for m in machines}, np.zeros((frames, 3)), [])
    k = 0
    for i in range(frames):
        start = i * dt
        while k < len(pending) and pending[k][0] - 1e-9 <= start:
            crowd.send(pending[k][1])
            k += 1
        frame = crowd.update(dt)
        rec.time[i] = (i + 1) * dt
        for n in param_names:
            rec.parameters[n][i] = float(np.asarray(crowd.get(n))[0]) if hasattr(crowd, "get") else np.nan
        for m in machines:
            rec.states[m].append(str(np.asarray(crowd.state(m))[0]))
        mover = np.asarray(getattr(frame, "mover", np.eye(4)[None]))
        rec.mover[i] = mover[0, :3, 3]
        rec.events.append(_frame_events(frame))
        for n, w in _frame_weights(crowd, frame).items():
            rec.weights.setdefault(n, np.full(frames, np.nan))[i] = w
    rec.weights.update(state_weights(graph, crowd.trace().for_instance(0), rec.time, machines))
    return rec


def state_weights(graph: Any, trace: Any, times: np.ndarray, machines: Sequence[str]) -> dict[str, np.ndarray]:
    """Weight of each state of the given (top-level) machines at `times`, rebuilt from
    the trace of one instance and the transitions' fades: a transition at t0 with fade
    F brings its target from 0 to 1 over F (linear or smoothstep) while everything that
    was showing at t0 — a frozen mix when it interrupts another fade — goes to 0."""
    out: dict[str, np.ndarray] = {}
    for path in machines:
        mach = graph.machine(path)
        rows = np.flatnonzero(np.asarray(trace.machine) == mach.index)
        fades = {t.index: (t.fade, t.curve) for t in mach.transitions}
        names = [st.name for st in mach.states]
        w = np.zeros((len(names), len(times)))
        current = np.zeros(len(names))
        current[mach.initial] = 1.0
        start, fade, curve, target, before = -np.inf, 0.0, "linear", mach.initial, current.copy()

        def mix(t: np.ndarray) -> np.ndarray:
            a = np.ones_like(t) if fade <= 0 else np.clip((t - start) / fade, 0.0, 1.0)
            if curve == "smoothstep":
                a = a * a * (3 - 2 * a)
            one = np.zeros(len(names))
            one[target] = 1.0
            return (1 - a)[None, :] * before[:, None] + a[None, :] * one[:, None]

        edges = [float(trace.time[r]) for r in rows] + [np.inf]
        i = 0
        for k, r in enumerate([None, *rows]):
            if r is not None:
                t0 = float(trace.time[r])
                before = mix(np.array([t0]))[:, 0]          # what was showing, frozen
                fade, curve = fades.get(int(trace.transition[r]), (0.0, "linear"))
                start, target = t0, int(trace.target[r])
            j = np.searchsorted(times, edges[k], side="left")
            w[:, i:j] = mix(times[i:j])
            i = j
        for s_i, name in enumerate(names):
            if w[s_i].any():
                out[f"{path}/{name}"] = w[s_i]
    return out


LABEL_GAP = 0.012                     # an event label's width, as a fraction of the time axis


def _event_labels(t: np.ndarray, events: Sequence[Sequence[str]]) -> list[tuple[float, list[str]]]:
    """One label per run of frames whose events lie closer than a label's width (the
    rotated names would print over each other): at the run's first time, every name
    once, in order."""
    span = float(t[-1] - t[0]) if len(t) > 1 else 1.0
    labels: list[tuple[float, list[str]]] = []
    last = -np.inf
    for ti, names in zip(t, events):
        if not names:
            continue
        if labels and ti - last < LABEL_GAP * span:
            labels[-1][1].extend(n for n in names if n not in labels[-1][1])
        else:
            labels.append((float(ti), list(dict.fromkeys(names))))
        last = ti
    return labels


def _frame_events(frame: Any) -> list[str]:
    """Event names instance 0 saw in this frame (state enter/exit rows left out)."""
    ev = getattr(frame, "events", None)
    if ev is None or not hasattr(ev, "for_instance"):
        return []
    from ..runtime.events import KIND_NAMES
    skip = {i for i, k in enumerate(KIND_NAMES) if k in ("enter", "exit")}
    mine = ev.for_instance(0)
    return [str(n) for n, k in zip(mine.names, np.asarray(mine.kind)) if int(k) not in skip]


def _frame_weights(crowd: Any, frame: Any) -> dict[str, float]:
    """Node weights of instance 0, when the runtime reports them (`frame.weights` or
    `crowd.weights()` as a mapping node -> (count,) array)."""
    source = getattr(frame, "weights", None)
    if source is None and callable(getattr(crowd, "weights", None)):
        source = crowd.weights()
    if not isinstance(source, Mapping):
        return {}
    return {str(n): float(np.asarray(w).reshape(-1)[0]) for n, w in source.items()}


def plot_record(rec: RunRecord, path: str | os.PathLike, *, title: str = "", dpi: int = 80) -> Path:
    """Draw a `RunRecord`: parameters, state timelines, mover, weights, events."""
    plt = pyplot()
    panels = []
    if rec.parameters:
        panels.append("parameters")
    if rec.states:
        panels.append("states")
    panels.append("mover")
    if rec.weights:
        panels.append("weights")
    heights = [1.0 + 0.35 * max(len(rec.states) - 1, 0) if p == "states" else 1.6 for p in panels]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, sum(heights) + 0.8), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": heights}, dpi=dpi)
    t = rec.time
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    for ax, panel in zip(axes[:, 0], panels):
        if panel == "parameters":
            for c, (n, v) in enumerate(rec.parameters.items()):
                ax.plot(t, v, color=PALETTE[c % len(PALETTE)], lw=1.3, label=n)
            ax.legend(fontsize=7, loc="upper right", frameon=False)
            ax.set_ylabel("parameters", fontsize=8)
        elif panel == "states":
            _state_timelines(ax, t, dt, rec.states)
        elif panel == "mover":
            for c, (axis, k) in enumerate((("x", 0), ("y (height)", 1), ("z", 2))):
                ax.plot(t, rec.mover[:, k], color=PALETTE[c], lw=1.3, label=f"mover {axis}")
            ax.legend(fontsize=7, loc="upper left", frameon=False)
            ax.set_ylabel("mover (m)", fontsize=8)
        else:
            for c, (n, v) in enumerate(rec.weights.items()):
                ax.plot(t, v, color=PALETTE[c % len(PALETTE)], lw=1.2, label=n)
            ax.set_ylim(-0.05, 1.05)
            ax.legend(fontsize=6.5, ncol=3, loc="upper right", frameon=False)
            ax.set_ylabel("weights", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    top = axes[0, 0]
    for ti, names in zip(t, rec.events):
        if names:
            for ax in axes[:, 0]:
                ax.axvline(ti, color="#b03a2e", lw=0.6, alpha=0.5)
    for ti, names in _event_labels(t, rec.events):
        top.annotate(", ".join(names), (ti, 1.0), xycoords=("data", "axes fraction"), rotation=90, fontsize=6,
                     va="bottom", ha="center", color="#b03a2e", annotation_clip=False)
    axes[-1, 0].set_xlabel("time (s)", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9, y=0.995)
    fig.tight_layout()          # it makes room for the event names above the first panel
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _state_timelines(ax: Any, t: np.ndarray, dt: float, states: Mapping[str, list[str]]) -> None:
    """One row per machine: a bar per stretch of frames in the same state, labelled."""
    colours: dict[str, str] = {}
    for row, (machine, seq) in enumerate(states.items()):
        y = len(states) - 1 - row
        start = 0
        for i in range(1, len(seq) + 1):
            if i == len(seq) or seq[i] != seq[start]:
                name = seq[start]
                colour = colours.setdefault(name, PALETTE[len(colours) % len(PALETTE)])
                x0, x1 = t[start] - dt, t[i - 1]
                ax.barh(y, x1 - x0, left=x0, height=0.7, color=colour, alpha=0.35, edgecolor=colour)
                ax.text((x0 + x1) / 2, y, name, ha="center", va="center", fontsize=7, clip_on=True)
                start = i
    ax.set_yticks(range(len(states)))
    ax.set_yticklabels(list(states)[::-1], fontsize=7)
    ax.set_ylabel("states", fontsize=8)


def plot_run(graph_path: str | os.PathLike, path: str | os.PathLike, *, duration: float = 3.0, fps: float = 60.0,
             sets: Mapping[str, float] | None = None, events: Sequence[tuple[float, str]] = (),
             roots: Sequence[str | os.PathLike] = (), dpi: int = 80) -> Path:
    """Load a graph, run one instance and plot the run (see `record_run`)."""
    import graphrt
    graph = graphrt.load(graph_path, roots=roots)
    rec = record_run(graph, duration=duration, fps=fps, sets=sets, events=events)
    return plot_record(rec, path, title=f"{Path(graph_path).name}: {duration:g} s at {fps:g} fps", dpi=dpi)
