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

Speed (docs/performance.md): the root scope runs in equal chunks of at most
`ROOT_CHUNK` instances (bounded buffers, identical results). Every op writes into a buffer kept in the runtime
state from frame to frame (`_buffer`: one per op, player and machine) instead of fresh
arrays, whose page faults cost more than the copies. The root's result is the one new
pose per update (a Frame owns its arrays): it is allocated first and handed down as
`dest`, so the output op — through a `combine`'s base and a machine whose rows are all
in one state, down to a state body's output op — writes straight into it. A machine
whose rows are in several states (or fading) hands each state body its rows of the
result and of the fade sources (`blend.Rows`): a clip state or an `add`/`add_scale`
output writes them there itself on the compiled backend, so the machine copies nothing
for that state (`PLACE_BODIES`), and its fading rows are dissolved in place there
(`blend.dissolve(rows=)`). A fused blend
space of clips that is the one part of such a `combine` (the crowd's aim grid) computes
only the part's masked slots, straight into the base (`_combine_fused`); its weight
rules — clip times, player weights, `blend.weight_plan` — are one compiled call too
(`graphrt.fast.fused.blend_plan` as `Kernels.blend_plan`, `FUSED_PLAN`). A clip read
only as the delta of an `add`/`add_scale` (the locomotion body's lean) is sampled in
that node's kernel call (`Kernels.additive(clip=)`, `FUSED_CLIP_ADD`).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..pose import Pose
from . import blend
from .advance import blendspace_weights
from .schedule import MachineOp, PlayerOp, PoseOp
from .state import NO_SOURCE, SNAPSHOT, Env, RuntimeState, values


ROOT_CHUNK = 4096
"""The root scope is evaluated in equal chunks of at most this many instances. Every op
is row-wise, so chunks give the same result bit for bit; chunks bound the frame buffers
(about 15 KB per instance of a chunk in float64, so ≤ 61 MB whatever N) and keep them
nearer the caches, while each chunk pays the Python walk of the schedule once. Since
blend spaces of clips run fused (no K input buffers), larger chunks won: N = 10,000
float32 2048 → 4096 about 4 % faster, 8192 about 7 %, N = 100,000 even
(docs/performance.md)."""


FUSED_PLAN = True
"""A fused blend space's times, weights and weight rules come from one compiled pass
(`graphrt.fast.fused.blend_plan`); tests turn it off to compare with the numpy steps."""

FUSED_CLIP_ADD = True
"""On the compiled backend, a clip that only an `add`/`add_scale` reads as its delta (the
crowd's lean) is sampled inside that node's kernel (`Kernels.additive(clip=)`): one
dispatch and no separate player evaluation; tests turn it off to compare."""

PLACE_BODIES = True
"""On the compiled backend, a state body's output op writes its rows straight into its
machine's result and fade sources (`blend.Rows`) where it can; tests turn it off to
check that the frames are those of the copying path bit for bit."""


def evaluate_scope(st: RuntimeState, scope_id: int, rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    """The output pose (len(rows) rows) and weight of scope `scope_id` for `rows`.

    The root scope's result is a new pose the caller owns: it is allocated here and the
    ops that produce it write straight into it (`_evaluate_scope`'s `dest`), a chunk at
    a time; other scopes may return the runtime's reused buffers."""
    n = rows.shape[0]
    if scope_id != 0:
        return _evaluate_scope(st, scope_id, rows)[:2]
    layout = st.graph.layout
    out = layout.new_pose(n, st.dtype, component_major=True)
    if n <= ROOT_CHUNK:
        pose, w, _ = _evaluate_scope(st, scope_id, rows, out)
        _place(out, pose)
        return out, w
    weight = np.empty(n)
    size = -(-n // -(-n // ROOT_CHUNK))     # equal chunks: no small remainder paying a whole walk
    for a in range(0, n, size):
        b = min(a + size, n)
        dest = Pose(out.floats[a:b], out.quats[a:b])
        pose, w, _ = _evaluate_scope(st, scope_id, rows[a:b], dest)
        _place(dest, pose)
        weight[a:b] = w
    return out, weight


def _place(dest: Pose, pose: Pose) -> None:
    """Copy `pose` into `dest` unless it is already there."""
    if pose.floats is not dest.floats or pose.quats is not dest.quats:
        dest.floats[...], dest.quats[...] = pose.floats, pose.quats


def _evaluate_scope(st: RuntimeState, scope_id: int, rows: np.ndarray, dest: Pose | None = None,
                    ) -> tuple[Pose, np.ndarray, bool]:
    """The scope's output pose and weight, and whether that pose is *owned*: arrays that
    only this result uses — new ones, or an op's own buffer kept in the runtime state, or
    `dest` — so that its one reader may overwrite them (a player's pose is not: its
    buffer is the player's).

    `dest` (a pose of len(rows) rows, often a view into the caller's result) is where the
    caller wants the output: the output op writes there when it can (and a `combine`
    output lets its base write there first, then assembles in place). Callers check
    whether the result *is* `dest` and copy it in when not."""
    g = st.graph
    scope = g.scopes[scope_id]
    ops = scope.ops
    n = rows.shape[0]
    placed = None
    if type(dest) is blend.Rows:
        # A state body placed in its machine's result (`_evaluate_machine`): only the
        # output op may write there, and only a clip or an `add`/`add_scale` does.
        placed, dest = dest, None
    if n and len(ops) == 1 and isinstance(ops[0], PlayerOp):
        # A scope that plays one clip (a state `{clip: …}`): the walk below would come to
        # this call, after its passes (about 15 µs per scope).
        if placed is not None:
            return placed, _sample_placed(st, ops[0].player, rows, placed), True
        pose, w = sample_player(st, ops[0].player, rows, dest)
        return pose, w, dest is not None and pose.floats is dest.floats
    env = Env(st, rows, scope.machine)
    facts: list = [None] * len(ops)      # the op's factor values: scalars or (n,) arrays
    reads_in: list = [None] * len(ops)   # per input: where its coefficient is non-zero
    may: list = [None] * len(ops)        # may contribute: (n,) bool or a Python bool
    for i, op in enumerate(ops):
        if isinstance(op, PlayerOp):
            may[i] = ~st.p_done[op.player, rows] if g.players[op.player].end == "stop" else True
        elif op.inputs:
            facts[i], nz = reads_in[i] = _factors(op, env, n)
            if op.kind == "blendspace" and n > 1 and all(may[j] is True for j in op.inputs):
                may[i] = facts[i][1].any(axis=1)
                continue
            acc = False
            for k, j in enumerate(op.inputs):
                c = nz[k]
                acc = acc | (may[j] if c is None else (may[j] & c))
            may[i] = acc
        else:
            may[i] = True
    need: list = [None] * len(ops)
    fusion = _fusion_plan(st, scope_id)
    if st.prune:
        need[scope.output] = True
        machines, demands = _demand_plan(st, scope_id, fusion)
        # Machines are evaluated even where their weight is 0: their last pose is the
        # snapshot a later interrupted fade starts from, so it must not depend on pruning.
        for i in machines:
            need[i] = True
        for i in range(len(ops) - 1, -1, -1):
            ni = need[i]
            if ni is None:
                continue
            nz = None if reads_in[i] is None else reads_in[i][1]
            for k, j in demands[i]:
                c = None if nz is None else nz[k]
                nk = ni & may[j]
                if c is not None:
                    nk = c if nk is True else nk & c
                need[j] = nk if need[j] is None else need[j] | nk
    else:
        need = [True] * len(ops)

    poses: list[Pose | None] = [None] * len(ops)
    weights: list[np.ndarray | None] = [None] * len(ops)
    owned = [False] * len(ops)
    reads, chain = _scope_plan(st, scope_id)
    deferred: dict = {}                  # fused blend spaces a combine evaluates (`_FusedRows`)
    skip = fusion.players if fusion is not None else ()
    deltas = _delta_clip_plan(st, scope_id) if FUSED_CLIP_ADD and st.kernels is not None else None
    for i, op in enumerate(ops):
        sel = need[i]
        if sel is None or sel is False or i in skip:
            continue          # not needed, or a clip of a fused blend space (sampled in its kernel)
        if deltas and i in deltas and _whole(sel):
            continue          # the delta clip of an add/add_scale: sampled in its kernel (`_add_clip`)
        sub = None
        if isinstance(sel, np.ndarray) and not sel.all():
            if not sel.any():
                continue
            sub = np.flatnonzero(sel)
        if fusion is not None and i in fusion.blends:
            comb = fusion.combines.get(i)
            if comb is not None and _whole(need[comb[0]]):
                # The one part of a combine: its weight rules now, its kernel inside the
                # combine, which it writes straight into (`_combine_fused`).
                deferred[i] = rows_plan = _fused_weights(st, fusion, scope_id, i, rows, sub, facts[i])
                weights[i] = rows_plan.out_w if sub is None else _spread(rows_plan.out_w, sub, n)
                continue
            into = dest if dest is not None and sub is None and chain[i] else None
            if sub is None and into is None:
                into = _op_buffer(st, (scope_id, i), n)
            pose, w = _evaluate_fused(st, fusion, scope_id, i, rows, sub, facts[i], into)
            owned[i] = True
            if sub is not None:
                pose, w = _scatter(st, (scope_id, i), pose, w, sub, n)
            poses[i], weights[i] = pose, w
            continue
        if sub is not None:
            if isinstance(op, PlayerOp):
                # Sampled straight into the op's full-batch buffer: no gather, no scatter.
                poses[i], weights[i] = sample_player_rows(st, op.player, rows, sub, (scope_id, i))
                continue
        into = dest if dest is not None and sub is None and chain[i] else None
        if placed is not None and i == scope.output and op.kind in ("add", "add_scale"):
            into = placed              # (the output op is needed on every row: sub is None)
        if isinstance(op, MachineOp):
            pose, w, owned[i] = _evaluate_machine(st, op.machine, rows if sub is None else rows[sub], into)
        elif isinstance(op, PlayerOp):
            pose, w = sample_player(st, op.player, rows, into)
            owned[i] = into is not None and pose.floats is into.floats
        else:
            if sub is None and into is None and not isinstance(op, PoseOp):
                into = _op_buffer(st, (scope_id, i), n)   # the op's own buffer, kept across frames
            if deltas and op.kind in ("add", "add_scale") and poses[op.inputs[-1]] is None \
                    and op.inputs[-1] in deltas:
                j = op.inputs[-1]
                hit = _add_clip(st, op, rows, poses[op.inputs[0]], weights[op.inputs[0]], facts[i],
                                deltas[j], into) if sub is None else None
                if hit is not None:
                    poses[i], weights[i] = hit
                    owned[i] = True
                    continue
                poses[j], weights[j] = sample_player(st, ops[j].player, rows)   # declined
            # A combine assembles in its base's pose when that is owned and read by it alone.
            if sub is None and op.kind == "combine" and op.has_base and owned[op.inputs[0]] \
                    and reads[op.inputs[0]] == 1:
                into = poses[op.inputs[0]]
            if deferred and op.kind == "combine" and op.inputs[-1] in deferred:
                pose, w = _combine_fused(st, scope_id, op, n, poses, weights, facts[i], reads_in[i][1],
                                         deferred[op.inputs[-1]], into)
            else:
                pose, w = _evaluate_op(st, op, rows, sub, env, poses, weights, facts[i],
                                       None if reads_in[i] is None else reads_in[i][1], into)
            owned[i] = True                # its buffer, `dest`, its base's, or new arrays
        if sub is not None:
            pose, w = _scatter(st, (scope_id, i), pose, w, sub, n)
            owned[i] = True
        poses[i], weights[i] = pose, w
    out = scope.output
    if poses[out] is None:   # only when n == 0
        return g.layout.rest_pose(n, st.dtype), np.zeros(n), True
    return poses[out], weights[out], owned[out]


def _scope_plan(st: RuntimeState, scope_id: int) -> tuple[list[int], list[bool]]:
    """Per op of the scope (cached): how many ops read its pose (the output counts as
    one more), and whether it writes into the caller's `dest` — the output op, and the
    base of a `combine` in that chain when nothing else reads it (the combine then
    assembles in place)."""
    cache = st.__dict__.setdefault("_scope_plans", {})
    held = cache.get(scope_id)
    if held is None:
        scope = st.graph.scopes[scope_id]
        reads = [0] * len(scope.ops)
        for op in scope.ops:
            for j in op.inputs:
                reads[j] += 1
        reads[scope.output] += 1
        chain = [False] * len(scope.ops)
        i = scope.output
        while True:
            chain[i] = True
            op = scope.ops[i]
            if not (op.kind == "combine" and op.has_base and reads[op.inputs[0]] == 1):
                break
            i = op.inputs[0]
        held = cache[scope_id] = (reads, chain)
    return held


def _demand_plan(st: RuntimeState, scope_id: int, fusion) -> tuple[tuple[int, ...], list[list[tuple[int, int]]]]:
    """Per scope (cached): its machine ops (always needed) and, per op, the inputs whose
    demand the demand pass computes, as (input position, op index) — all but the clips
    of fused blend spaces, which are sampled in their blend space's kernel and whose
    demand is never read (12 of the crowd's 16 inputs: 2-3 numpy calls each)."""
    cache = st.__dict__.setdefault("_demand_plans", {})
    held = cache.get(scope_id)
    if held is None:
        ops = st.graph.scopes[scope_id].ops
        skip = fusion.players if fusion is not None else ()
        machines = tuple(i for i, op in enumerate(ops) if isinstance(op, MachineOp))
        demands = [[(k, j) for k, j in enumerate(op.inputs) if j not in skip] for op in ops]
        held = cache[scope_id] = (machines, demands)
    return held


def _delta_clip_plan(st: RuntimeState, scope_id: int) -> dict:
    """Per scope (cached): {player op: (player id, its clip's compiled sampler)} for the
    players that only an `add`/`add_scale` reads, as its delta, whose clips the compiled
    sampler covers and that never stop (weight 1 on every row): `_add_clip` samples them
    in the node's kernel. Empty on the numpy backend."""
    cache = st.__dict__.setdefault("_delta_clip_plans", {})
    held = cache.get(scope_id)
    if held is None:
        held = {}
        kern = st.kernels
        if kern is not None:
            g = st.graph
            ops = g.scopes[scope_id].ops
            reads, _ = _scope_plan(st, scope_id)
            for op in ops:
                if op.kind not in ("add", "add_scale") or len(op.inputs) != 2:
                    continue
                j = op.inputs[1]
                if not isinstance(ops[j], PlayerOp) or reads[j] != 1 or j == op.inputs[0]:
                    continue
                p = g.players[ops[j].player]
                clip = g.clips[p.clip].clip
                sampler = None if p.end == "stop" else clip._compiled_sampler(clip._plan(st.dtype), kern)
                if sampler is not None:
                    held[j] = (ops[j].player, sampler)
        cache[scope_id] = held
    return held


def _add_clip(st: RuntimeState, op, rows: np.ndarray, base: Pose | None, wbase, facts, delta,
              into) -> tuple | None:
    """An `add`/`add_scale` whose delta is a planned clip (`_delta_clip_plan`) in one
    kernel call (`blend.layered_clip`), into `into` (a pose or `blend.Rows`); None when
    that declines (no base pose, root motion on the clip, a kernel's case)."""
    pid, sampler = delta
    if base is None or into is None or pid in st.p_delta:
        return None
    scratch = _op_buffer(st, ("player", pid), rows.shape[0])   # the player's own buffer
    f = facts[0] if op.kind == "add_scale" else None
    return blend.layered_clip(st.graph.layout, base, wbase, sampler, _clip_times(st, pid, rows), scratch, f,
                              into, st.kernels)


class _Fusion(NamedTuple):
    """The blend spaces of a scope that run as one compiled pass over their clips
    (`graphrt.fast.fused`): `blends` maps such an op to its `_FusedBlend`; `players`
    holds its inputs (player ops read by nothing else), which are not evaluated apart;
    `combines` maps such a blend space that is the one part of a `combine` with a base
    (and read by nothing else) to that combine's op index and its clips' tables on the
    part's mask (`fast.fused.mask_tables`): its kernel computes only the mask's slots,
    straight into the combine's result (`_combine_fused`). `plan` computes a fused blend
    space's weight rules in one call (`_fused_weights`; the backend's `Kernels.blend_plan`,
    None: numpy's steps)."""

    blends: dict
    players: frozenset
    combines: dict
    plan: object          # `Kernels.blend_plan` (or None): the blend spaces' weight rules compiled


class _FusedBlend(NamedTuple):
    tables: object            # graphrt.fast.fused.ClipTables
    players: np.ndarray       # (K,) player ids of the inputs
    stops: np.ndarray         # (K,) the player ends at its clip's end (weight 0 once done)
    start: np.ndarray         # (K,) the clips' start and end (source times)
    end: np.ndarray
    duration: np.ndarray      # (K,) the played length a loop adds (`_clip_times`)
    cycle: np.ndarray         # (K,) the clip itself wraps (`Clip.wrap_times`)
    loops: np.ndarray         # (K,) a looping player on a clip that does not cycle
    has_delta: np.ndarray     # (K,) root motion: the mover columns carry p_delta
    any_stop: bool            # whether any of stops / loops / cycle / has_delta is set,
    any_loop: bool            # decided at load time so the frame skips those passes
    any_cycle: bool
    any_delta: bool


def _fusion_plan(st: RuntimeState, scope_id: int) -> _Fusion | None:
    """The scope's `_Fusion` (cached per scope), or None when none of its ops fuses: the
    backend has no `weighted_clips`, or no blend space has only clips as inputs that
    are the kernel's case (`fast.fused.clip_tables`: LINEAR quaternions in one group,
    floats rest values plus constant or LINEAR groups, no Hermite tracks)."""
    cache = st.__dict__.setdefault("_fusion_plans", {})
    if scope_id in cache:
        return cache[scope_id]
    plan = None
    kern = st.kernels
    if kern is not None and kern.weighted_clips is not None and st.graph.layout.num_quats:
        ops = st.graph.scopes[scope_id].ops
        reads, _ = _scope_plan(st, scope_id)
        blends, players = {}, set()
        for i, op in enumerate(ops):
            if op.kind == "blendspace" and all(isinstance(ops[j], PlayerOp) and reads[j] == 1 for j in op.inputs):
                fused = _fused_blend(st, [ops[j].player for j in op.inputs])
                if fused is not None:
                    blends[i] = fused
                    players.update(op.inputs)
        if blends:
            combines = {}
            for c, op in enumerate(ops):
                # Only a blend space this combine alone reads (`reads` counts the scope's
                # output too): its pose is never built, and its tables are cut to this mask.
                if (op.kind == "combine" and op.has_base and len(op.inputs) == 2 and op.inputs[1] in blends
                        and reads[op.inputs[1]] == 1 and op.inputs[0] != op.inputs[1]):
                    masked = _fused_blend(st, [ops[j].player for j in ops[op.inputs[1]].inputs], op.masks[0].quats)
                    if masked is not None:
                        combines[op.inputs[1]] = (c, masked.tables)
            plan = _Fusion(blends, frozenset(players), combines, kern.blend_plan)
    cache[scope_id] = plan
    return plan


def _fused_blend(st: RuntimeState, pids: list[int], slots: np.ndarray | None = None) -> _FusedBlend | None:
    """A `_FusedBlend` of the players `pids`, or None when a clip is not the kernel's
    case; with `slots`, its tables hold only those quaternion slots."""
    g = st.graph
    groups, floats = [], []
    for pid in pids:
        clip = g.clips[g.players[pid].clip].clip
        cp = clip._plan(st.dtype)
        fgroups = () if cp.sampled is None else cp.sampled.groups
        if not (cp.quats_whole and len(cp.quat_pack.groups) == 1 and cp.dtype == st.dtype and cp.hermite is None):
            return None
        groups.append(cp.quat_pack.groups[0])
        # A group's pack columns (a slice or indices) through the pack's layout columns.
        floats.append((np.asarray(cp.rest_floats),
                       [(fg, np.asarray(cp.sampled_cols, dtype=np.intp)[np.arange(cp.sampled.num_tracks)[fg.columns]])
                        for fg in fgroups]))
    tables = st.kernels.clip_tables(groups, st.dtype, floats) if slots is None else \
        st.kernels.clip_tables(groups, st.dtype, floats, slots=slots)
    if tables is None:
        return None
    clips = [g.clips[g.players[pid].clip] for pid in pids]
    ends = [g.players[pid].end for pid in pids]
    stops = np.array([e == "stop" for e in ends])
    cycle = np.array([c.clip.wrap == "cycle" for c in clips])
    loops = np.array([c.clip.wrap != "cycle" and e == "loop" for c, e in zip(clips, ends)])
    has_delta = np.array([pid in st.p_delta for pid in pids])
    return _FusedBlend(
        tables, np.array(pids, dtype=np.intp), stops,
        np.array([c.clip.start for c in clips]), np.array([c.clip.end for c in clips]),
        np.array([c.duration for c in clips]), cycle, loops, has_delta,
        bool(stops.any()), bool(loops.any()), bool(cycle.any()), bool(has_delta.any()))


def _fused_inputs(st: RuntimeState, fb: _FusedBlend, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the K clips of a fused blend space on rows `r`: their source times (K, m) —
    `_clip_times` then `Clip.wrap_times`, element for element —, their players' weights
    (K, m) and root-motion deltas (K, m, 6)."""
    span = _span(r)
    t = _players_rows(st.p_time, fb.players, r, span)
    if fb.any_loop:
        t = np.where(fb.loops[:, None], _players_rows(st.p_loops, fb.players, r, span) * fb.duration[:, None] + t, t)
    t = fb.start[:, None] + t
    if fb.any_cycle:
        start, dur = fb.start[:, None], fb.end[:, None] - fb.start[:, None]
        outside = fb.cycle[:, None] & ((t < start) | (t > fb.end[:, None]))
        if outside.any():
            with np.errstate(divide="ignore", invalid="ignore"):
                wrapped = np.where(dur > 0.0, start + np.mod(t - start, np.where(dur > 0.0, dur, 1.0)), start)
            t = np.where(outside, wrapped, t)
    if fb.any_stop:
        w = np.where(fb.stops[:, None], ~_players_rows(st.p_done, fb.players, r, span), True).astype(np.float64)
    else:
        w = np.ones(t.shape)             # players that never stop weigh 1 (`sample_player`)
    return t, w, _fused_deltas(st, fb, r)


def _fused_deltas(st: RuntimeState, fb: _FusedBlend, r: np.ndarray) -> np.ndarray:
    """The K clips' root-motion deltas (K, m, 6) on rows `r` (zeros for clips without)."""
    if not fb.any_delta:
        return _NO_DELTA                  # never read: no clip carries root motion
    delta = np.zeros((len(fb.players), r.shape[0], 6))
    for k in np.flatnonzero(fb.has_delta):
        delta[k] = st.p_delta[int(fb.players[k])][r]
    return delta


_NO_DELTA = np.zeros((1, 1, 6))


def _players_rows(a: np.ndarray, players: np.ndarray, r: np.ndarray, span) -> np.ndarray:
    """``a[players[:, None], r]`` of a (players, instances) array: rows of the players,
    then the instances' columns — a slice where `r` runs on (`span`). The same values;
    the broadcast fancy index cost 47 µs for 9 × 1,000, this 2.5 (7 where r is not a run)."""
    if isinstance(span, slice):
        return a[players, span]
    return a.take(players, axis=0).take(r, axis=1)


class _FusedRows(NamedTuple):
    """A fused blend space's weight rules on its rows ``rows[sub]``: the clips' source
    times, root-motion deltas, the players' weights times the coefficients (`ws`), the
    coefficients, and `blend.weight_plan`'s effective coefficients, output weight, dead
    rows, used inputs and heaviest inputs."""

    fb: _FusedBlend
    sub: np.ndarray | None
    times: np.ndarray
    delta: np.ndarray
    ws: np.ndarray
    coeffs: np.ndarray
    ef: np.ndarray
    out_w: np.ndarray
    dead: np.ndarray
    used: list
    heavy: np.ndarray | None


def _fused_weights(st: RuntimeState, fusion: _Fusion, scope_id: int, i: int, rows: np.ndarray, sub,
                   facts) -> _FusedRows:
    """Fused blend space op `i` on rows `rows[sub]`: `blend.weighted`'s weight rules (an
    input's weight is its player's, 0 where its coefficient is 0, as the pruned per-op
    path has it)."""
    op = st.graph.scopes[scope_id].ops[i]
    fb = fusion.blends[i]
    r = rows if sub is None else rows[sub]
    m = r.shape[0]
    f = [_sl(x, sub) for x in facts]
    coeffs = np.asarray(f[0], dtype=np.float64).reshape(m, len(op.inputs))
    # One compiled pass for the times, weights and weight rules (about 30 numpy calls
    # per blend space: 25-30 µs at N = 1); numpy's where a cycling clip must wrap.
    hit = fusion.plan(st.p_time, st.p_loops, st.p_done, fb.players, r, fb.start, fb.end, fb.duration, fb.cycle,
                      fb.loops, fb.stops, coeffs, f[1], st.dtype) if FUSED_PLAN and fusion.plan is not None else None
    if hit is not None:
        times, ws, ef, out_w, dead, used, heavy = hit
        delta = _fused_deltas(st, fb, r)
    else:
        times, w, delta = _fused_inputs(st, fb, r)
        ws = w.T * f[1]
        ef, out_w, dead, used, heavy = blend.weight_plan(coeffs, ws, st.dtype, st.kernels)
    return _FusedRows(fb, sub, times, delta, ws, coeffs, ef, out_w, dead, used, heavy)


def _evaluate_fused(st: RuntimeState, fusion: _Fusion, scope_id: int, i: int, rows: np.ndarray, sub, facts,
                    into: Pose | None) -> tuple[Pose, np.ndarray]:
    """Fused blend space op `i` on rows `rows[sub]`: its weight rules (`_fused_weights`),
    then one `weighted_clips` kernel that samples the clips itself, into `into` (None:
    a new pose)."""
    plan = _fused_weights(st, fusion, scope_id, i, rows, sub, facts)
    m = plan.out_w.shape[0]
    result = st.graph.layout.new_pose(m, st.dtype) if into is None else into
    return _fused_pose(st, plan, result), plan.out_w


def _fused_pose(st: RuntimeState, plan: _FusedRows, result: Pose) -> Pose:
    """The fused blend space's pose on its rows into `result`. Falls back to sampling
    the clips and `blend.weighted` if the kernel declines."""
    g = st.graph
    layout = g.layout
    fb = plan.fb
    m = plan.out_w.shape[0]
    if not plan.used:
        blend._rest_rows(layout, result, np.ones(m, dtype=bool))
        return result
    if st.kernels.weighted_clips(layout, fb.tables, plan.times, plan.delta, fb.has_delta, plan.ef, plan.used,
                                 plan.heavy, result):
        blend._rest_rows(layout, result, plan.dead)
        return result
    # Declined: sample the clips after all (as `sample_player`) and take the per-op path.
    ins = []
    for k, pid in enumerate(fb.players):
        clip = g.clips[g.players[int(pid)].clip].clip
        pose = clip.evaluate(plan.times[k], dtype=st.dtype, out=layout.new_pose(m, st.dtype), kernels=st.kernels)
        if fb.has_delta[k]:
            pose.floats[:, layout.mover_columns] = plan.delta[k]
        ins.append(pose)
    return blend.weighted(layout, ins, plan.ws, plan.coeffs, out=result, kernels=st.kernels)[0]


def _combine_fused(st: RuntimeState, scope_id: int, op, n: int, poses, weights, parts, nonzero,
                   plan: _FusedRows, into: Pose | None) -> tuple[Pose, np.ndarray]:
    """A `combine` (on all of its scope's rows) of a base and one part, a fused blend
    space whose weight rules ran (`plan`) but not its kernel: `blend.combine` with the
    part as a `direct` writer, so the kernel computes only the mask's slots, straight
    into the combine's result (`fast.fused.weighted_clips` with `mask=`: 50 of the crowd's 64 slots,
    and no copy of them into the base). Results are bit for bit those of evaluating the
    blend space and combining its pose; a kernel that declines gives that pose."""
    layout = st.graph.layout
    base, wbase = poses[op.inputs[0]], weights[op.inputs[0]]
    if base is None:
        base, wbase = layout.rest_pose(n, st.dtype), np.zeros(n)
    w = weights[op.inputs[1]]
    c = nonzero[1]
    if c is not None:
        w = w * c
    mask = op.masks[0]
    i = op.inputs[1]
    tables = _fusion_plan(st, scope_id).combines[i][1]

    def direct(result: Pose, alpha):
        sub = plan.sub
        out_rows = _arange(st, n) if sub is None else sub
        if plan.used and st.kernels.weighted_clips(
                layout, tables, plan.times, plan.delta, plan.fb.has_delta, plan.ef, plan.used, plan.heavy,
                result, mask=mask, rows=out_rows, alpha=alpha, dead=plan.dead):
            return None
        m = plan.out_w.shape[0]
        pose = _fused_pose(st, plan, _op_buffer(st, (scope_id, i), m) if sub is None else layout.new_pose(m, st.dtype))
        return pose if sub is None else _scatter(st, (scope_id, i), pose, plan.out_w, sub, n)[0]

    part = blend.CombinePart(None, w, mask, parts[0], direct=direct)
    return blend.combine(layout, base, wbase, [part], kernels=st.kernels, out=into)


def _whole(sel) -> bool:
    """Whether a demand (`_evaluate_scope`'s need) covers every row."""
    return sel is True or (isinstance(sel, np.ndarray) and bool(sel.all()))


def _spread(w: np.ndarray, sub: np.ndarray, n: int) -> np.ndarray:
    """(n,) weights: `w` on rows `sub`, 0 elsewhere."""
    full = np.zeros(n)
    full[sub] = w
    return full


def _arange(st: RuntimeState, n: int) -> np.ndarray:
    """0 … n−1 (intp, read-only), kept with the frame buffers."""
    buffers = st.__dict__.setdefault("_scatter_buffers", {})
    held = buffers.get("arange")
    if held is None or held.shape[0] < n:
        held = buffers["arange"] = np.arange(max(n, min(st.count, ROOT_CHUNK)), dtype=np.intp)
        held.flags.writeable = False
    return held[:n]


def _value(expr, env: Env):
    """A scalar for constant expressions, else an (n,) float array."""
    if expr.fn is None:
        return expr.const
    return np.asarray(expr.fn(env), dtype=np.float64)


def _unit(expr, env: Env):
    v = _value(expr, env)
    return min(max(v, 0.0), 1.0) if np.ndim(v) == 0 else np.clip(v, 0.0, 1.0)


def _nonzero(c, n: int):
    """Where a coefficient is non-zero: a Python bool for a scalar (and for one row:
    cheaper than numpy calls on (1,) arrays), else an (n,) bool array."""
    if np.ndim(c) == 0:
        return bool(c != 0)
    m = c != 0
    return bool(m[0]) if n == 1 else m


def _factors(op, env: Env, n: int) -> tuple[list, list]:
    """(factor values, per-input reads) of a blend op: where each input's coefficient is
    non-zero (the input matters there), or None where the input is always read. A
    blendspace's factors are its (n, K) weights and their non-zero mask."""
    k = op.kind
    if k == "dissolve":
        t = _unit(op.factors[0], env)
        return [t], [_nonzero(1.0 - t, n), _nonzero(t, n)]
    if k in ("bilinear", "trilinear"):
        f = [_unit(x, env) for x in op.factors]
        out = []
        for corner in range(1 << len(f)):
            c = 1.0
            for d, x in enumerate(f):
                c = c * (x if (corner >> d) & 1 else 1.0 - x)
            out.append(_nonzero(c, n))
        return f, out
    if k == "blendspace":
        w = blendspace_weights(op, env, n)
        nz = w != 0
        return [w, nz], (nz[0].tolist() if n == 1 else [nz[:, s] for s in range(w.shape[1])])
    if k == "combine":
        parts = [_unit(w, env) for w in op.weights]
        return parts, ([None] if op.has_base else []) + [_nonzero(p, n) for p in parts]
    return [_value(f, env) for f in op.factors], [None] * len(op.inputs)


def _sl(v, sub):
    """`v` restricted to rows `sub` (scalars stay scalars)."""
    return v if sub is None or np.ndim(v) == 0 else v[sub]


def _take(pose: Pose, w: np.ndarray, sub):
    if sub is None:
        return pose, w
    return Pose(pose.floats[sub], pose.quats[sub]), w[sub]


def _buffer(st: RuntimeState, key: tuple, n: int, fshape: tuple, qshape: tuple, dtype) -> Pose:
    """The first `n` rows of a pose buffer kept in the runtime state under `key`
    (capacity a root chunk, or `n` when more; zeros when new). Frame scratch, not state: never
    snapshotted, contents only meaningful until the op's consumers have run.

    Quaternions are component-major — the first 4·n·N values of one flat array seen as
    a (4, n, N) block, exposed as its (n, N, 4) transposed view — so each component plane
    is contiguous for every n and the compiled kernels run with unit strides (a (4, cap,
    N) buffer cut to n rows would not be contiguous; measured 5–10× slower in numba).
    Rows of earlier frames are not kept in place when n changes, only finite values."""
    buffers = st.__dict__.setdefault("_scatter_buffers", {})
    held = buffers.get(key)
    # The views handed out are kept per n: most buffers see the same n frame after
    # frame, the state bodies' a few, and building a view costs 7 µs (a tenth of the
    # pose phase's Python at N = 100).
    if held is not None and held[2] == qshape and held[0].shape[1:] == fshape and held[0].dtype == dtype:
        view = held[3].get(n)
        if view is not None:
            return view
    q_rest = qshape[:-1]
    q_size = math.prod(q_rest) * qshape[-1]
    if (held is None or held[0].shape[0] < n or held[0].shape[1:] != fshape or held[2] != qshape
            or held[0].dtype != dtype or held[1].dtype != dtype):
        cap = max(n, min(st.count, ROOT_CHUNK))   # every scope sees at most a chunk of rows
        held = [np.zeros((cap,) + fshape, dtype=dtype), np.zeros(cap * q_size, dtype=dtype), qshape, {}]
        buffers[key] = held
    quats = held[1][: n * q_size].reshape((qshape[-1], n) + q_rest).transpose(1, 2, 0)
    views = held[3]
    if len(views) >= _VIEWS_KEPT:
        views.clear()
    view = views[n] = Pose(held[0][:n], quats)
    return view


_VIEWS_KEPT = 64
"""Views of one frame buffer kept (`_buffer`), at most: a state body's row count moves
by a few rows from frame to frame, so the same few come back."""


def _ones(st: RuntimeState, n: int) -> np.ndarray:
    """n ones, read-only (the weight of playing players), kept with the frame buffers."""
    buffers = st.__dict__.setdefault("_scatter_buffers", {})
    held = buffers.get("ones")
    if held is None or held.shape[0] < n:
        held = buffers["ones"] = np.ones(max(n, min(st.count, ROOT_CHUNK)))
        held.flags.writeable = False
    return held[:n]


def _op_buffer(st: RuntimeState, key, n: int) -> Pose:
    """`_buffer` for a whole pose of the graph's layout and dtype."""
    layout = st.graph.layout
    return _buffer(st, key, n, (layout.num_floats,), (layout.num_quats, 4), st.dtype)


def _scatter(st: RuntimeState, key: tuple[int, int], pose: Pose, w: np.ndarray, sub: np.ndarray, n: int):
    """A full-batch pose with `pose` in rows `sub`, weight 0 elsewhere.

    Consumers never read the other rows: there the input's coefficient or weight is 0,
    and it is passed to the blend functions as absent. So the pose lives in a buffer kept
    per op (`key` = scope, op index) from frame to frame: only rows `sub` are written,
    the others hold finite values of earlier frames (or zeros). Fresh full-batch arrays
    every frame cost more in page faults than the copy itself (docs/performance.md).
    A scope is evaluated at most once per update, so a buffer is never in use twice.
    """
    if pose.floats.dtype != pose.quats.dtype:   # pragma: no cover - poses are one dtype
        raise AssertionError("pose floats and quats differ in dtype")
    full = _buffer(st, key, n, pose.floats.shape[1:], pose.quats.shape[1:], pose.floats.dtype)
    floats, quats = full.floats, full.quats
    floats[sub] = pose.floats
    quats[sub] = pose.quats
    wf = np.zeros(n)
    wf[sub] = w
    return Pose(floats, quats), wf


def _evaluate_op(st: RuntimeState, op, rows: np.ndarray, sub, env: Env, poses, weights, facts, nonzero,
                 into: Pose | None = None):
    """One blend or pose op on rows `rows[sub]` (all of `rows` when sub is None). `into`
    (None: new arrays) receives the result: the op's buffer, the caller's `dest`, or a
    `combine`'s base (assembled in place)."""
    g = st.graph
    layout = g.layout
    r = rows if sub is None else rows[sub]
    m = r.shape[0]
    if isinstance(op, PoseOp):
        return _pose_op(st, op, r, env if sub is None else Env(st, r, env.machine))
    # An input whose coefficient is 0 on a row is passed as absent there (weight 0), in
    # pruned and unpruned runs alike: the blend then copies the other inputs exactly.
    f = [_sl(x, sub) for x in facts]
    if op.kind == "blendspace":
        present = [j for j in op.inputs if poses[j] is not None]
        if present:
            # All K input weights as one (m, K) matrix (weights are never negative, so
            # `weighted`'s clip to >= 0 leaves them as they are): one product, no K
            # columns. An input not evaluated has weight 0 and is never read: another
            # input's pose stands in for it.
            zero = st.zeros[:m]
            ws = np.stack([zero if poses[j] is None else weights[j] if sub is None else weights[j][sub]
                           for j in op.inputs], axis=1)
            ws *= f[1]
            filler = _take(poses[present[0]], weights[present[0]], sub)[0]
            ins = [filler if poses[j] is None or j == present[0] else _take(poses[j], weights[j], sub)[0]
                   for j in op.inputs]
            return blend.weighted(layout, ins, ws, f[0], out=into, kernels=st.kernels)
    ins = []
    for k, j in enumerate(op.inputs):
        if poses[j] is None:
            ins.append((None, 0.0))
            continue
        pose, w = _take(poses[j], weights[j], sub)
        c = nonzero[k]
        if c is not None:
            w = w * _sl(c, sub)
        ins.append((pose, w))
    if any(p is None for p, _ in ins):
        rest = layout.rest_pose(m, st.dtype)
        ins = [(rest, np.zeros(m)) if p is None else (p, w) for p, w in ins]
    k = op.kind
    kern = st.kernels
    out = into
    if k == "dissolve":
        (a, wa), (b, wb) = ins
        return blend.dissolve(layout, a, wa, b, wb, f[0], out=out, kernels=kern)
    if k == "add":
        (a, wa), (b, wb) = ins
        return blend.add(layout, a, wa, b, wb, out=out, kernels=kern)
    if k == "subtract":
        (a, wa), (b, wb) = ins
        return blend.subtract(layout, a, wa, b, wb, out=out)
    if k == "scale":
        (a, wa), = ins
        return blend.scale(layout, a, wa, f[0], out=out)
    if k == "add_scale":
        (a, wa), (b, wb) = ins
        return blend.add_scale(layout, a, wa, b, wb, f[0], out=out, kernels=kern)
    if k in ("bilinear", "trilinear"):
        return blend.multilinear(layout, [p for p, _ in ins], [w for _, w in ins], f, out=out, kernels=kern)
    if k == "blendspace":
        return blend.weighted(layout, [p for p, _ in ins], [w for _, w in ins], f[0], out=out, kernels=kern)
    if k == "combine":
        base, wbase = (ins[0] if op.has_base else (None, None))
        parts_in = ins[1:] if op.has_base else ins
        parts = [blend.CombinePart(p, w, op.masks[i], f[i]) for i, (p, w) in enumerate(parts_in)]
        return blend.combine(layout, base, wbase, parts, kernels=kern, out=out)
    if k == "mirror":
        (a, wa), = ins
        return blend.mirror(layout, a, wa, out=out)
    if k == "clamp":
        (a, wa), = ins
        return blend.clamp(layout, a, wa, out=out)
    raise AssertionError(f"unknown op kind {k}")


def sample_player(st: RuntimeState, pid: int, rows: np.ndarray, out: Pose | None = None,
                  ) -> tuple[Pose, np.ndarray]:
    """The player's clip at its current time for `rows`, into `out` (default: the
    player's buffer, kept across frames); weight 0 once stopped."""
    g = st.graph
    p = g.players[pid]
    clip = g.clips[p.clip]
    # A player is sampled once per scope evaluation, so its buffer is free to reuse; the
    # root's result is a new pose (`evaluate_scope`), so no Frame sees this buffer.
    buf = _op_buffer(st, ("player", pid), rows.shape[0]) if out is None else out
    pose = clip.clip.evaluate(_clip_times(st, pid, rows), dtype=st.dtype, out=buf, kernels=st.kernels)
    floats, quats = pose.floats, pose.quats
    delta = st.p_delta.get(pid)
    if delta is not None:
        # Root motion: the mover channels carry this update's change, blended like the pose.
        floats[:, g.layout.mover_columns] = delta[rows]
    w = (~st.p_done[pid, rows]).astype(np.float64) if p.end == "stop" else _ones(st, rows.shape[0])
    return Pose(floats, quats), w


def _sample_placed(st: RuntimeState, pid: int, rows: np.ndarray, place: blend.Rows) -> np.ndarray:
    """`sample_player` for `rows` written where `place` says (`blend.Rows`: the first
    `split` rows into the machine's result, the others into its fade sources), so the
    machine copies nothing; the same sampling kernels and values. Returns the weight."""
    g = st.graph
    p = g.players[pid]
    clip = g.clips[p.clip].clip
    t = _clip_times(st, pid, rows)
    c = place.split
    delta = st.p_delta.get(pid)
    for target, part in ((place.pose, slice(0, c)), (place.second, slice(c, rows.shape[0]))):
        at = place.rows[part]
        if at.shape[0]:
            clip.evaluate(t[part], dtype=st.dtype, out=target, kernels=st.kernels, rows=at)
            if delta is not None:
                target.floats[at[:, None], g.layout.mover_columns] = delta[rows[part]]
    return (~st.p_done[pid, rows]).astype(np.float64) if p.end == "stop" else _ones(st, rows.shape[0])


def sample_player_rows(st: RuntimeState, pid: int, rows: np.ndarray, sub: np.ndarray,
                       key: tuple[int, int]) -> tuple[Pose, np.ndarray]:
    """`sample_player` for rows `rows[sub]` only, written into rows `sub` of the op's
    full-batch buffer (`_scatter`'s contract: other rows keep finite filler, weight 0)."""
    g = st.graph
    p = g.players[pid]
    r = rows[sub]
    n = rows.shape[0]
    full = _op_buffer(st, key, n)
    g.clips[p.clip].clip.evaluate(_clip_times(st, pid, r), dtype=st.dtype, out=full, kernels=st.kernels,
                                  rows=sub)
    delta = st.p_delta.get(pid)
    if delta is not None:
        full.floats[sub[:, None], g.layout.mover_columns] = delta[r]
    w = np.zeros(n)
    w[sub] = (~st.p_done[pid, r]) if p.end == "stop" else 1.0
    return full, w


def _clip_times(st: RuntimeState, pid: int, rows: np.ndarray) -> np.ndarray:
    """Source times of player `pid`'s clip for `rows`: its local time, plus the loops it
    made when the clip itself does not cycle."""
    p = st.graph.players[pid]
    clip = st.graph.clips[p.clip]
    t = st.p_time[pid, rows]
    if clip.clip.wrap != "cycle" and p.end == "loop":
        t = st.p_loops[pid, rows] * clip.duration + t
    return clip.clip.start + t


def _pose_op(st: RuntimeState, op: PoseOp, rows: np.ndarray, env: Env) -> tuple[Pose, np.ndarray]:
    m = rows.shape[0]
    if op.clip >= 0:
        floats, quats = st.graph.clips[op.clip].sample(values(op.time, env, m))
    else:
        floats = np.tile(op.floats.astype(st.dtype), (m, 1))
        quats = np.tile(op.quats.astype(st.dtype), (m, 1, 1))
    for col, expr in op.values:
        floats[:, col] = values(expr, env, m)
    return Pose(floats, quats), np.ones(m)


def _span(rows: np.ndarray):
    """`rows` as a slice when they are consecutive ascending ids, else as they are:
    assigning a pose to a slice is several times faster than to a fancy index."""
    n = rows.shape[0]
    if n and int(rows[-1]) - int(rows[0]) + 1 == n and (n == 1 or bool(np.all(rows[1:] > rows[:-1]))):
        return slice(int(rows[0]), int(rows[0]) + n)
    return rows


def fade_weight(st: RuntimeState, mid: int, rows: np.ndarray) -> np.ndarray:
    """Weight of the incoming state for fading rows: elapsed / duration through the curve."""
    u = np.clip(st.fade_el[mid, rows] / np.maximum(st.fade_dur[mid, rows], 1e-300), 0.0, 1.0)
    smooth = st.fade_curve[mid, rows] == 1
    if smooth.any():
        u = np.where(smooth, u * u * (3.0 - 2.0 * u), u)
    return u


def evaluate_machine(st: RuntimeState, mid: int, rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    """The machine's pose for `rows`: its current states' bodies, cross-dissolved where fading."""
    return _evaluate_machine(st, mid, rows)[:2]


def _evaluate_machine(st: RuntimeState, mid: int, rows: np.ndarray, dest: Pose | None = None,
                      ) -> tuple[Pose, np.ndarray, bool]:
    """`evaluate_machine`, plus whether the pose is owned (`_evaluate_scope`); the result
    goes to `dest` when given (a single state's body writes there itself)."""
    g = st.graph
    mach = g.machines[mid]
    layout = g.layout
    n = rows.shape[0]
    cur = st.cur[mid, rows]
    src = st.src[mid, rows]
    fading = src != NO_SOURCE
    any_fade = bool(fading.any())
    if n and not any_fade and (n == 1 or bool((cur == cur[0]).all())):
        states = cur[:1]                  # one state and no fade (always at N = 1): no sort
    else:
        # The states current or fading out on some row, ascending (np.union1d's result;
        # counting is a few µs cheaper than its sort).
        live_src = src >= 0
        present = np.bincount(cur, minlength=len(mach.states))
        if live_src.any():
            present += np.bincount(src[live_src], minlength=len(mach.states))
        states = np.flatnonzero(present)
    if states.shape[0] == 1 and not any_fade:
        # Every row in one state, no fade: the body's pose is the machine's.
        out, w_out, owned = _evaluate_scope(st, mach.states[int(states[0])].body, rows, dest)
    else:
        owned = True
        out = _op_buffer(st, ("machine", mid), n) if dest is None else dest
        w_out = np.zeros(n)
        if any_fade:
            # The fade sources, compact: row k of `src_pose` belongs to fading row f[k].
            f = np.flatnonzero(fading)
            slot = np.full(n, -1, dtype=np.intp)
            slot[f] = np.arange(f.shape[0])
            src_pose = _op_buffer(st, ("fade source", mid), f.shape[0])
            src_w = np.zeros(f.shape[0])
        for s in states:
            # The body runs once per state, on the rows where the state is current and
            # then those where it is the fade source: two runs of its result, one copy each
            # — or none, when the body's output op writes them where they go itself (a
            # clip or an `add`/`add_scale` on the compiled backend: `blend.Rows`). The
            # copies cost about 0.2 µs per character at N = 1,000.
            at = np.flatnonzero(cur == s)
            c = at.shape[0]
            to = at
            if any_fade:
                as_src = np.flatnonzero(src == s)
                if as_src.shape[0]:
                    at = np.concatenate((at, as_src))
                    to = np.concatenate((to, slot[as_src]))
            if st.kernels is not None and PLACE_BODIES:
                place = blend.Rows(out, to, c, src_pose if any_fade else out)
                pose, w, _ = _evaluate_scope(st, mach.states[int(s)].body, rows[at], place)
                if pose is place:
                    w_out[at[:c]] = w[:c]
                    if c < at.shape[0]:
                        src_w[to[c:]] = w[c:]
                    continue
            else:
                pose, w = evaluate_scope(st, mach.states[int(s)].body, rows[at])
            if c == at.shape[0]:
                out.floats[at], out.quats[at], w_out[at] = pose.floats, pose.quats, w
            else:
                out.floats[at[:c]], out.quats[at[:c]], w_out[at[:c]] = pose.floats[:c], pose.quats[:c], w[:c]
                k = slot[at[c:]]
                src_pose.floats[k], src_pose.quats[k], src_w[k] = pose.floats[c:], pose.quats[c:], w[c:]
        if any_fade:
            snap = src[f] == SNAPSHOT
            if snap.any():
                src_pose.floats[snap], src_pose.quats[snap] = st.snapshots[mid].get(rows[f[snap]])
                src_w[snap] = 1.0
            u = fade_weight(st, mid, rows[f])
            # In place in the fading rows of `out` (no gather and scatter of them).
            w_out[f] = blend.dissolve(layout, src_pose, src_w, out, w_out[f], u, out=out, rows=f,
                                      kernels=st.kernels)[1]
    if mach.has_fades:
        at = _span(rows)
        st.last_f[mid][at] = out.floats
        st.last_q[mid][at] = out.quats
        st.out_valid[mid, at] = True
    return out, w_out, owned
