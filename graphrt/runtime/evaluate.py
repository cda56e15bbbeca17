"""Pose phase: evaluate each scope's ops for the instances that need them.

`evaluate_scope(st, scope, rows)` runs a scope's ops in their fixed order on the batch
`rows` (global instance ids) and returns the output pose (len(rows) rows) and weight.
Three passes, all over arrays:

1. *may-contribute*, bottom-up: a stopped player's weight is 0; a blend node may
   contribute where one of its inputs with a non-zero coefficient may;
2. *demand*, top-down from the output: an input is needed on the rows where its
   consumer is needed, its coefficient is non-zero and it may contribute. With
   `prune=False` every op is needed on every row;
3. *evaluate*, bottom-up: each op computes only its needed rows (gathered when they are
   not all of them); rows it skips keep finite filler and weight 0.

Machine ops are always needed on all of their scope's rows (their last pose is the
frozen snapshot an interrupted fade starts from, which must not depend on pruning);
their inputs — the states' bodies — are pruned inside as usual.

Pruning cannot change a result: H6's blend functions never read an input on a row
where its effective coefficient or weight is 0, and rows with t = 0 or 1 are exact
copies, so pruned and unpruned runs are identical bit for bit (tested).

A machine op evaluates the body of each state that is current or a live fade source
for some of its rows, each body once on the union of those rows, then cross-dissolves
fading rows from the source (or the frozen snapshot) to the current state.
"""
from __future__ import annotations

import numpy as np

from ..pose import Pose
from . import blend
from .advance import blendspace_weights
from .schedule import BlendOp, BlendspaceOp, CombineOp, MachineOp, PlayerOp, PoseOp
from .state import NO_SOURCE, SNAPSHOT, Env, RuntimeState, values


def evaluate_scope(st: RuntimeState, scope_id: int, rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    g = st.graph
    scope = g.scopes[scope_id]
    ops = scope.ops
    n = rows.shape[0]
    env = Env(st, rows, scope.machine)
    coefs: list[list | None] = [None] * len(ops)
    may: list[np.ndarray] = [None] * len(ops)  # type: ignore[list-item]
    ones = np.ones(n, dtype=bool)
    for i, op in enumerate(ops):
        if isinstance(op, PlayerOp):
            may[i] = ~st.p_done[op.player, rows] if g.players[op.player].end == "stop" else ones
        elif op.inputs:
            c = coefs[i] = pruning_coefficients(op, env, n)
            acc = np.zeros(n, dtype=bool)
            for k, j in enumerate(op.inputs):
                acc |= may[j] if c[k] is None else (may[j] & (c[k] != 0))
            may[i] = acc
        else:
            may[i] = ones
    need: list[np.ndarray | None] = [None] * len(ops)
    if st.prune:
        need[scope.output] = ones
        # Machines are evaluated even where their weight is 0: their last pose is the
        # snapshot a later interrupted fade starts from, so it must not depend on pruning.
        for i, op in enumerate(ops):
            if isinstance(op, MachineOp):
                need[i] = ones
        for i in range(len(ops) - 1, -1, -1):
            ni = need[i]
            if ni is None:
                continue
            c = coefs[i]
            for k, j in enumerate(ops[i].inputs):
                nk = ni & may[j] if c is None or c[k] is None else ni & may[j] & (c[k] != 0)
                need[j] = nk if need[j] is None else need[j] | nk
    else:
        need = [ones] * len(ops)

    poses: list[Pose | None] = [None] * len(ops)
    weights: list[np.ndarray | None] = [None] * len(ops)
    for i, op in enumerate(ops):
        sel = need[i]
        if sel is None or not sel.any():
            continue
        sub = None if sel.all() else np.flatnonzero(sel)
        pose, w = _evaluate_op(st, op, rows, sub, env, poses, weights, coefs[i])
        if sub is not None:
            pose, w = _scatter(st, pose, w, sub, n)
        poses[i], weights[i] = pose, w
    out = scope.output
    if poses[out] is None:   # only when n == 0
        return g.layout.rest_pose(n, st.dtype), np.zeros(n)
    return poses[out], weights[out]


def pruning_coefficients(op, env: Env, n: int) -> list:
    """Per input: an (n,) coefficient array (0 where the input cannot matter), or None
    where the input is always read."""
    k = op.kind
    if k == "dissolve":
        t = np.clip(values(op.factors[0], env, n), 0.0, 1.0)
        return [1.0 - t, t]
    if k in ("bilinear", "trilinear"):
        f = [np.clip(values(x, env, n), 0.0, 1.0) for x in op.factors]
        out = []
        for corner in range(1 << len(f)):
            c = np.ones(n)
            for d, x in enumerate(f):
                c = c * (x if (corner >> d) & 1 else 1.0 - x)
            out.append(c)
        return out
    if k == "blendspace":
        w = blendspace_weights(op, env, n)
        return [w[:, s] for s in range(w.shape[1])]
    if k == "combine":
        parts = [np.clip(values(w, env, n), 0.0, 1.0) for w in op.weights]
        return ([None] if op.has_base else []) + parts
    return [None] * len(op.inputs)


def _take(pose: Pose, w: np.ndarray, sub):
    if sub is None:
        return pose, w
    return Pose(pose.floats[sub], pose.quats[sub]), w[sub]


def _scatter(st: RuntimeState, pose: Pose, w: np.ndarray, sub: np.ndarray, n: int):
    """A full-batch pose with `pose` in rows `sub`, the rest pose (weight 0) elsewhere.
    Consumers never read the other rows: there the input's coefficient or weight is 0,
    and it is passed to the blend functions as absent."""
    full = st.graph.layout.rest_pose(n, st.dtype)
    full.floats[sub] = pose.floats
    full.quats[sub] = pose.quats
    wf = np.zeros(n)
    wf[sub] = w
    return full, wf


def _evaluate_op(st: RuntimeState, op, rows: np.ndarray, sub, env: Env, poses, weights, coefs):
    g = st.graph
    layout = g.layout
    r = rows if sub is None else rows[sub]
    m = r.shape[0]
    if isinstance(op, PlayerOp):
        return sample_player(st, op.player, r)
    if isinstance(op, PoseOp):
        return _pose_op(st, op, r, env if sub is None else Env(st, r, env.machine))
    if isinstance(op, MachineOp):
        return evaluate_machine(st, op.machine, r)
    # An input whose coefficient is 0 on a row is passed as absent there (weight 0), in
    # pruned and unpruned runs alike: the blend then copies the other inputs exactly.
    ins = []
    for k, j in enumerate(op.inputs):
        if poses[j] is None:
            ins.append((layout.rest_pose(m, st.dtype), np.zeros(m)))
            continue
        pose, w = _take(poses[j], weights[j], sub)
        c = coefs[k]
        if c is not None:
            w = w * ((c if sub is None else c[sub]) != 0)
        ins.append((pose, w))
    e = env if sub is None else Env(st, r, env.machine)
    k = op.kind
    if k == "dissolve":
        (a, wa), (b, wb) = ins
        return blend.dissolve(layout, a, wa, b, wb, values(op.factors[0], e, m))
    if k == "add":
        (a, wa), (b, wb) = ins
        return blend.add(layout, a, wa, b, wb)
    if k == "subtract":
        (a, wa), (b, wb) = ins
        return blend.subtract(layout, a, wa, b, wb)
    if k == "scale":
        (a, wa), = ins
        return blend.scale(layout, a, wa, values(op.factors[0], e, m))
    if k == "add_scale":
        (a, wa), (b, wb) = ins
        return blend.add_scale(layout, a, wa, b, wb, values(op.factors[0], e, m))
    if k in ("bilinear", "trilinear"):
        return blend.multilinear(layout, [p for p, _ in ins], [w for _, w in ins],
                                 [values(f, e, m) for f in op.factors])
    if k == "blendspace":
        coeffs = blendspace_weights(op, e, m)
        return blend.weighted(layout, [p for p, _ in ins], [w for _, w in ins], coeffs)
    if k == "combine":
        base, wbase = (ins[0] if op.has_base else (None, None))
        parts_in = ins[1:] if op.has_base else ins
        parts = [blend.CombinePart(p, w, op.masks[i], values(op.weights[i], e, m))
                 for i, (p, w) in enumerate(parts_in)]
        return blend.combine(layout, base, wbase, parts)
    if k == "mirror":
        (a, wa), = ins
        return blend.mirror(layout, a, wa)
    if k == "clamp":
        (a, wa), = ins
        return blend.clamp(layout, a, wa)
    raise AssertionError(f"unknown op kind {k}")


def sample_player(st: RuntimeState, pid: int, rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    """The player's clip at its current time for `rows`; weight 0 once stopped."""
    g = st.graph
    p = g.players[pid]
    clip = g.clips[p.clip]
    t = st.p_time[pid, rows]
    if clip.clip.wrap != "cycle" and p.end == "loop":
        t = st.p_loops[pid, rows] * clip.duration + t
    floats, quats = clip.sample(t)
    delta = st.p_delta.get(pid)
    if delta is not None:
        # Root motion: the mover channels carry this update's change, blended like the pose.
        floats[:, g.layout.mover_columns] = delta[rows]
    w = (~st.p_done[pid, rows]).astype(np.float64) if p.end == "stop" else np.ones(rows.shape[0])
    return Pose(floats, quats), w


def _pose_op(st: RuntimeState, op: PoseOp, rows: np.ndarray, env: Env) -> tuple[Pose, np.ndarray]:
    m = rows.shape[0]
    if op.clip >= 0:
        floats, quats = st.graph.clips[op.clip].sample(values(op.time, env, m))
    else:
        c = st.graph.layout.constants(st.dtype)
        floats = np.tile(op.floats.astype(st.dtype), (m, 1))
        quats = np.tile(op.quats.astype(st.dtype), (m, 1, 1))
    for col, expr in op.values:
        floats[:, col] = values(expr, env, m)
    return Pose(floats, quats), np.ones(m)


def fade_weight(st: RuntimeState, mid: int, rows: np.ndarray) -> np.ndarray:
    """Weight of the incoming state for fading rows: elapsed / duration through the curve."""
    u = np.clip(st.fade_el[mid, rows] / np.maximum(st.fade_dur[mid, rows], 1e-300), 0.0, 1.0)
    smooth = st.fade_curve[mid, rows] == 1
    if smooth.any():
        u = np.where(smooth, u * u * (3.0 - 2.0 * u), u)
    return u


def evaluate_machine(st: RuntimeState, mid: int, rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    g = st.graph
    mach = g.machines[mid]
    layout = g.layout
    n = rows.shape[0]
    cur = st.cur[mid, rows]
    src = st.src[mid, rows]
    out = layout.rest_pose(n, st.dtype)
    w_out = np.zeros(n)
    fading = src != NO_SOURCE
    any_fade = bool(fading.any())
    src_pose = layout.rest_pose(n, st.dtype) if any_fade else None
    src_w = np.zeros(n) if any_fade else None
    live_src = src >= 0
    states = np.unique(cur) if not live_src.any() else np.union1d(cur, src[live_src])
    for s in states:
        sel_c = cur == s
        sel = sel_c | (src == s) if any_fade else sel_c
        pose, w = evaluate_scope(st, mach.states[int(s)].body, rows[sel])
        idx = np.flatnonzero(sel)
        in_c = sel_c[idx]
        out.floats[idx[in_c]] = pose.floats[in_c]
        out.quats[idx[in_c]] = pose.quats[in_c]
        w_out[idx[in_c]] = w[in_c]
        if any_fade and not in_c.all():
            in_s = ~in_c
            src_pose.floats[idx[in_s]] = pose.floats[in_s]
            src_pose.quats[idx[in_s]] = pose.quats[in_s]
            src_w[idx[in_s]] = w[in_s]
    if any_fade:
        snap = src == SNAPSHOT
        if snap.any():
            r = rows[snap]
            src_pose.floats[snap] = st.snap_f[mid][r]
            src_pose.quats[snap] = st.snap_q[mid][r]
            src_w[snap] = 1.0
        f = np.flatnonzero(fading)
        u = fade_weight(st, mid, rows[f])
        a = Pose(src_pose.floats[f], src_pose.quats[f])
        b = Pose(out.floats[f], out.quats[f])
        mixed, wm = blend.dissolve(layout, a, src_w[f], b, w_out[f], u)
        out.floats[f] = mixed.floats
        out.quats[f] = mixed.quats
        w_out[f] = wm
    if mach.has_fades:
        st.last_f[mid][rows] = out.floats
        st.last_q[mid][rows] = out.quats
        st.out_valid[mid, rows] = True
    return out, w_out
