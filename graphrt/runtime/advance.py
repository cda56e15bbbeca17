"""Advance phase: move every active player (and sync group) forward in time.

`advance_scope(st, scope, rows, start, passive)` advances the players of `scope` for
the instances `rows` from offset `start` (per row, seconds into the update) to the end
of the update, then recurses into the current state (and the live fade source) of each
machine in the scope. Players of zero blend weight advance too — weights only prune
the pose phase. Events the players raise (END, markers, clip events) are appended to
the update's `EventLog` at their exact offsets; `passive` rows (a fade's outgoing
side) still reach the host but fire no transitions.

`reset_scope` restarts a scope's players when its state is entered (and enters nested
machines), see `graphrt.runtime.machines.enter_state`.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from . import players
from .blendspace import BlendspaceKind
from .events import PASSIVE, PENDING, PLAYER
from .schedule import BlendspaceOp
from .state import Env, RuntimeState, values


# -- the per-scope plan (built once per compiled graph) ----------------------------------------

@dataclass(frozen=True, eq=False)
class LoopBlock:
    """The plain looping players of one scope — constant rate, never paused, no markers,
    no root motion — advanced together as one (k, n) array operation instead of k
    calls of `players.advance` (the same formula, element for element, so the results
    are identical). `players` indexes the first axis of the player arrays: a slice when
    the player ids are consecutive (views, no gather)."""

    players: slice | np.ndarray
    rates: np.ndarray          # (k, 1) clip seconds per second
    durations: np.ndarray      # (k, 1)
    inverse: np.ndarray        # (k, 1) 1 / duration, as players.advance computes it
    ids: np.ndarray            # (k,) intp: the player ids, for the compiled kernel


@dataclass(frozen=True, eq=False)
class SyncPlan:
    """A sync group's shortcuts: `unit_rate` when every member plays at the constant
    rate 1 (the group rate is then exactly 1), `block` when every member is a plain
    looping player (advanced together with their (n, k) member rates), `columns` when
    the driver is a blendspace whose inputs are the members themselves: the members'
    weights are then its weight columns (`ALL`: the columns in order), which is what
    `sync_weights` computes as 1·w. `durations` (k, 1) and `inverse` (k,) = 1 / d as the
    sync table's `rates` computes them."""

    unit_rate: bool
    block: LoopBlock | None
    columns: slice | np.ndarray | None = None
    durations: np.ndarray | None = None
    inverse: np.ndarray | None = None


ALL = slice(None)


@dataclass(frozen=True, eq=False)
class AdvancePlan:
    """What `advance_scope` does for one scope: the loop block, the other unsynced
    players one by one, the sync groups and the machines. `silent`: only loop blocks
    (no single players, no machines, every sync group a block), so advancing it raises
    no events and one row's result does not depend on which other rows come along."""

    block: LoopBlock | None
    singles: tuple[int, ...]
    syncs: tuple[int, ...]
    machines: tuple[int, ...]
    sync_plans: tuple[SyncPlan, ...] = ()     # per entry of `syncs`
    silent: bool = False
    restart: "RestartPlan | None" = None
    # The scope's one sync group (a block) and its loop block as one block, sync members
    # first, when their player ids run on: one (k, n) advance instead of two.
    fused: LoopBlock | None = None


@dataclass(frozen=True, eq=False)
class RestartPlan:
    """A scope's players restart (phase None) at constant clip times `times` (k, 1), the
    times `reset_players` computes one by one, when none depends on the rows (a rate
    expression deciding whether a non-looping player starts at its end): written as one
    (k, n) block per state array. `players` indexes the player arrays like a loop block's."""

    players: slice | np.ndarray
    times: np.ndarray


def _loops_plainly(p, clip) -> bool:
    """Loops, is never paused, has no markers and no root motion."""
    return (p.end == "loop" and p.paused.is_const and not p.paused.const and clip.duration > 0
            and clip.marker_times.size == 0 and (clip.root_motion is None or not clip.root_motion.has_motion))


def _plain_loop(p, clip) -> bool:
    return p.sync < 0 and p.rate.is_const and _loops_plainly(p, clip)


def _block(pids: list[int], players_, clips) -> LoopBlock:
    consecutive = pids == list(range(pids[0], pids[0] + len(pids)))
    index = slice(pids[0], pids[-1] + 1) if consecutive else np.array(pids, dtype=np.intp)
    d = [float(clips[players_[pid].clip].duration) for pid in pids]
    rates = np.array([[float(players_[pid].rate.const) if players_[pid].rate.is_const else np.nan] for pid in pids])
    return LoopBlock(index, rates, np.array(d).reshape(-1, 1), np.array([1.0 / x for x in d]).reshape(-1, 1),
                     np.array(pids, dtype=np.intp))


def _sync_plan(grp, scopes, players_, clips) -> SyncPlan:
    members = [players_[pid] for pid in grp.players]
    unit = all(p.rate.is_const and p.rate.const == 1.0 and p.paused.is_const and not p.paused.const
               for p in members)
    plain = all(_loops_plainly(p, clips[p.clip]) for p in members)
    columns = None
    if (grp.driver >= 0 and scopes[grp.scope].ops[grp.driver].kind == "blendspace"
            and all(len(path) == 1 and path[0][0] == grp.driver for path in grp.paths)):
        pos = [path[0][1] for path in grp.paths]
        columns = ALL if pos == list(range(len(scopes[grp.scope].ops[grp.driver].inputs))) else \
            np.array(pos, dtype=np.intp)
    d = np.array([float(clips[p.clip].duration) for p in members])
    return SyncPlan(unit, _block(list(grp.players), players_, clips) if plain else None, columns,
                    d.reshape(-1, 1), 1.0 / d)


def _start_time(p, clip) -> float | None:
    """The clip time `reset_players` starts player p at (phase None), None when it
    depends on the rows."""
    d = clip.duration
    if p.sync >= 0 and d > 0:
        return float(np.mod(clip.sync_offset + 0.0 * d, d))
    t = min(max(p.start, 0.0), max(d, 0.0))
    if p.end != "loop" and p.start == 0.0 and d > 0:
        if p.rate.fn is not None:
            return None
        if p.rate.const is not None and p.rate.const < 0:
            return float(d)
    return float(t)


def _restart_plan(pids: list[int], players_, clips) -> RestartPlan | None:
    times = [_start_time(players_[pid], clips[players_[pid].clip]) for pid in pids]
    if not pids or any(t is None for t in times):
        return None
    consecutive = pids == list(range(pids[0], pids[0] + len(pids)))
    index = slice(pids[0], pids[-1] + 1) if consecutive else np.array(pids, dtype=np.intp)
    return RestartPlan(index, np.array(times).reshape(-1, 1))


def _fused_block(block: LoopBlock | None, sync_plans: tuple[SyncPlan, ...]) -> LoopBlock | None:
    if block is None or len(sync_plans) != 1 or sync_plans[0].block is None:
        return None
    a, b = sync_plans[0].block, block
    if not (isinstance(a.players, slice) and isinstance(b.players, slice) and a.players.stop == b.players.start):
        return None
    return LoopBlock(slice(a.players.start, b.players.stop), np.vstack([a.rates, b.rates]),
                     np.vstack([a.durations, b.durations]), np.vstack([a.inverse, b.inverse]),
                     np.concatenate([a.ids, b.ids]))


def build_advance_plans(scopes, players_, clips, syncs) -> tuple[AdvancePlan, ...]:
    """One `AdvancePlan` per scope (players_ and clips: the graph's `Player`s and
    `BoundClip`s)."""
    plans = []
    for scope in scopes:
        synced = {pid for gid in scope.syncs for pid in syncs[gid].players}
        free = [pid for pid in scope.players if pid not in synced]
        loop = [pid for pid in free if _plain_loop(players_[pid], clips[players_[pid].clip])]
        block = _block(loop, players_, clips) if loop else None
        singles = tuple(pid for pid in free if pid not in loop)
        sync_plans = tuple(_sync_plan(syncs[gid], scopes, players_, clips) for gid in scope.syncs)
        silent = not singles and not scope.machines and all(sp.block is not None for sp in sync_plans)
        plans.append(AdvancePlan(block, singles, tuple(scope.syncs), tuple(scope.machines), sync_plans, silent,
                                 _restart_plan(list(scope.players), players_, clips),
                                 _fused_block(block, sync_plans)))
    return tuple(plans)


# -- advancing ---------------------------------------------------------------------------------

def advance_scope(st: RuntimeState, scope_id: int, rows: np.ndarray, start: np.ndarray,
                  passive: np.ndarray) -> None:
    if rows.shape[0] == 0:
        return
    g = st.graph
    plan = g.advance_plans[scope_id]
    env = Env(st, rows, g.scopes[scope_id].machine, offset=start) if plan.singles or plan.syncs else None
    if plan.fused is not None:
        sp = plan.sync_plans[0]
        k = sp.durations.shape[0]
        rates = np.empty((plan.fused.durations.shape[0], rows.shape[0]))
        rates[:k] = _sync_rates(st, plan.syncs[0], env, rows.shape[0], sp)
        rates[k:] = plan.block.rates
        _advance_block(st, plan.fused, rows, start, rates)
    else:
        for gid, sp in zip(plan.syncs, plan.sync_plans):
            _advance_sync(st, gid, rows, start, passive, env, sp)
        if plan.block is not None:
            _advance_block(st, plan.block, rows, start)
    if plan.singles:
        for pid in plan.singles:
            _advance_player(st, pid, rows, start, passive, _player_rate(g.players[pid], env, rows.shape[0]))
    for mid in plan.machines:
        advance_machine(st, mid, rows, start, passive)


def _advance_block(st: RuntimeState, block: LoopBlock, rows: np.ndarray, start: np.ndarray,
                   rates: np.ndarray | None = None) -> None:
    """`players.advance` (end mode loop) for every player of the block at once, at the
    block's constant rates or at `rates` (k, n)."""
    if st.kernels is not None:
        # The compiled backend: one call instead of ~12 numpy calls, the same bits.
        fast_module("players").advance_block(st.p_time, st.p_loops, st.p_rate, st.p_at, block.ids, rows, start,
                                             block.rates if rates is None else rates, block.durations,
                                             block.inverse, st.dt)
        return
    P = block.players
    every = rows is st.all_idx
    key = P if every else (P, rows) if isinstance(P, slice) else np.ix_(P, rows)
    if rates is None:
        rates = block.rates
    # A looping player is never stopped (p_done stays False: only end mode stop sets it),
    # so nothing is frozen and p_done needs no update.
    d = block.durations
    # (take() gathers the (k, n) block about 3x faster than mixed slice/fancy indexing)
    raw = (st.p_time[P] if every else st.p_time[P].take(rows, axis=1)) + rates * (st.dt - start)
    n, phase = players.loop_phase(raw, d, block.inverse)   # as players.advance: phase in [0, d)
    st.p_time[key] = phase
    if every:
        st.p_loops[P] += n.astype(np.int64)
    else:
        st.p_loops[key] = st.p_loops[P].take(rows, axis=1) + n.astype(np.int64)
    st.p_rate[key] = rates
    st.p_at[key] = st.dt


_FAST: dict = {}


def fast_module(name: str):
    """The module `graphrt.fast.<name>`, imported on first use (it imports numba, which
    only the compiled backend needs); a dict lookup afterwards, on the per-frame path.
    The control phases' one way to reach their compiled steps (players, blend-space
    weights, the mover)."""
    module = _FAST.get(name)
    if module is None:
        module = _FAST[name] = importlib.import_module(f"graphrt.fast.{name}")
    return module


def advance_machine(st: RuntimeState, mid: int, rows: np.ndarray, start: np.ndarray,
                    passive: np.ndarray) -> None:
    """Advance the current state of machine `mid` (and its live fade source, passively)."""
    mach = st.graph.machines[mid]
    if rows is st.all_idx:      # views, no gathers (only read here)
        cur, src = st.cur[mid], st.src[mid]
    else:
        cur, src = st.cur[mid, rows], st.src[mid, rows]
    if cur.shape[0] == 1 or (cur == cur[0]).all():
        # One state for every row (always at N = 1): no gathers.
        advance_scope(st, mach.states[int(cur[0])].body, rows, start, passive)
        if src[0] >= 0 and (cur.shape[0] == 1 or (src == src[0]).all()):
            advance_scope(st, mach.states[int(src[0])].body, rows, start, np.ones(rows.shape[0], dtype=bool))
            return
        if cur.shape[0] == 1:
            return
        fading = src >= 0
        sources = distinct(src[fading]) if np.count_nonzero(fading) else []
        merged = ()
    else:
        fading = src >= 0
        sources = distinct(src[fading]) if np.count_nonzero(fading) else []
        states = distinct(cur)
        # A silent state that is current on some rows and the fade source of others
        # advances once over both (one pass instead of two; it logs nothing, so no
        # event order can change). The others keep their order: current, then sources.
        plans = st.graph.advance_plans
        merged = [s for s in sources if s in states and plans[mach.states[s].body].silent]
        for s in states:
            if s in merged:
                from_src = src == s
                sel = (cur == s) | from_src
                advance_scope(st, mach.states[s].body, rows[sel], start[sel], (passive | from_src)[sel])
                continue
            sel = cur == s
            advance_scope(st, mach.states[s].body, rows[sel], start[sel], passive[sel])
    for s in sources:
        if s in merged:
            continue
        sel = src == s
        advance_scope(st, mach.states[s].body, rows[sel], start[sel],
                      np.ones(np.count_nonzero(sel), dtype=bool))


def distinct(states: np.ndarray) -> list[int]:
    """The distinct values of a non-negative int array, ascending (np.unique's order at
    a quarter of its cost for a handful of states)."""
    return np.bincount(states).nonzero()[0].tolist()


EVERY = slice(None)


def split(keys: np.ndarray) -> list[tuple[int, slice | np.ndarray]]:
    """(value, selector) per distinct value of a non-negative int array, ascending, with
    `selector` a boolean mask — or `EVERY` (a basic slice: a view, no gather) when one
    value covers every row, the usual case (a transition's instances all leave its
    source state), which saves the bincount, the compare and the gathers."""
    if keys.shape[0] == 0:
        return []
    first = int(keys[0])
    if keys.shape[0] == 1 or (keys == first).all():
        return [(first, EVERY)]
    return [(s, keys == s) for s in distinct(keys)]


def _advance_player(st: RuntimeState, pid: int, rows: np.ndarray, start: np.ndarray,
                    passive: np.ndarray, rate: np.ndarray) -> None:
    g = st.graph
    p = g.players[pid]
    clip = g.clips[p.clip]
    if (st.kernels is not None and p.end != "loop" and clip.duration > 0 and not clip.marker_times.size
            and pid not in st.p_delta):
        # The compiled backend, for a player that holds, stops or sends an event at its
        # end (no markers, no root motion): one call instead of ~25, the same bits.
        offset = np.empty(rows.shape[0])
        ended = fast_module("players").advance_clamped(st.p_time, st.p_done, st.p_rate, st.p_at, pid, rows, start,
                                                       rate, st.dt, clip.duration, p.end == "stop", offset)
        if ended and p.end == "event":
            r = np.flatnonzero(~np.isnan(offset))
            st.log.add(rows[r], start[r] + offset[r], p.end_event, scope=p.scope, kind=PLAYER,
                       source=pid, status=np.where(passive[r], PASSIVE, PENDING))
        return
    state = players.PlayerState(st.p_loops[pid, rows], st.p_time[pid, rows], st.p_done[pid, rows])
    res = players.advance(state, rate, st.dt - start, clip.duration, p.end,
                          markers=clip.marker_times if clip.marker_times.size else None)
    new = res.state
    delta = st.p_delta.get(pid)
    if delta is not None:
        delta[rows] = clip.root_motion.delta(state, new)
    st.p_time[pid, rows] = new.phase
    st.p_loops[pid, rows] = new.loops
    st.p_done[pid, rows] = new.stopped
    st.p_rate[pid, rows] = rate
    st.p_at[pid, rows] = st.dt
    hits = res.markers
    if len(hits):
        r = hits.instance
        st.log.add(rows[r], start[r] + hits.offset, clip.marker_events[hits.marker], scope=p.scope,
                   kind=PLAYER, source=pid, status=np.where(passive[r], PASSIVE, PENDING))
    if p.end == "event":
        r = np.flatnonzero(res.ended)
        if r.size:
            st.log.add(rows[r], start[r] + res.end_offset[r], p.end_event, scope=p.scope, kind=PLAYER,
                       source=pid, status=np.where(passive[r], PASSIVE, PENDING))


def _advance_sync(st: RuntimeState, gid: int, rows: np.ndarray, start: np.ndarray,
                  passive: np.ndarray, env: Env, plan: SyncPlan | None = None) -> None:
    """Phase-lock a sync group: each member plays at its `_sync_rates` rate."""
    rates = _sync_rates(st, gid, env, rows.shape[0], plan)
    if plan is not None and plan.block is not None:
        _advance_block(st, plan.block, rows, start, rates)
        return
    for k, pid in enumerate(st.graph.syncs[gid].players):
        _advance_player(st, pid, rows, start, passive, rates[k])


def _sync_rates(st: RuntimeState, gid: int, env: Env, n: int, plan: SyncPlan | None) -> np.ndarray:
    """(members, n) rates rᵢ = rate·dᵢ·Σ ŵⱼ/dⱼ (`graphrt.runtime.sync`), the lecture's
    formulas for two players; the group rate is the weight-blended rate of the members
    (1 unless they say otherwise). Callers only read the result: the rates of members at
    rate 1 weighed by a blend space that reads parameters only are kept (`memo_for`)."""
    g = st.graph
    grp = g.syncs[gid]
    if plan is not None and plan.columns is not None and plan.unit_rate:
        driver = g.scopes[grp.scope].ops[grp.driver]
        memo = memo_for(env, n, driver, driver.axes)
        if memo is not None:
            rates = memo.get(grp)
            if rates is None:
                rates = memo[grp] = _group_rates(st, gid, env, n, plan)
            return rates
    return _group_rates(st, gid, env, n, plan)


def _group_rates(st: RuntimeState, gid: int, env: Env, n: int, plan: SyncPlan | None) -> np.ndarray:
    """`_sync_rates` computed."""
    g = st.graph
    grp = g.syncs[gid]
    if plan is not None and plan.columns is not None:
        w = blendspace_weights(g.scopes[grp.scope].ops[grp.driver], env, n)
        if plan.columns is not ALL:
            w = w[:, plan.columns]
    else:
        w = sync_weights(st, gid, env, n)
    total = w.sum(axis=1)
    if plan is not None and plan.unit_rate:
        if plan.inverse is not None and total.min() > 0:       # (NaN: False, as (total > 0).all())
            # The common case in fewer numpy calls, the same operations: weights are ≥ 0
            # and every row weighs something, so the table's normalisation is w / total
            # and the member rates are dᵢ·(ŵ @ 1/d) (rate 1).
            return plan.durations * ((w / total[:, None]) @ plan.inverse)
        rate = 1.0      # Σ wᵢ·1 / Σ wᵢ is exactly 1, and 1 where every weight is 0
    else:
        rates = np.stack([_player_rate(g.players[pid], env, n) for pid in grp.players], axis=1)
        rate = np.where(total > 0, (w * rates).sum(axis=1) / np.where(total > 0, total, 1.0), rates[:, 0])
    w = np.where(total[:, None] > 0, w, 1.0)
    return g.sync_tables[gid].rates(w, rate).T


def _player_rate(p, env: Env, n: int) -> np.ndarray:
    rate = values(p.rate, env, n)
    if not p.paused.is_const or p.paused.const:
        rate = np.where(values(p.paused, env, n) != 0, 0.0, rate)
    return rate


def sync_weights(st: RuntimeState, gid: int, env: Env, n: int) -> np.ndarray:
    """(n, members) blend weights of a sync group's players under its driver node."""
    g = st.graph
    grp = g.syncs[gid]
    k = len(grp.players)
    if grp.driver < 0:
        return np.ones((n, k))
    scope = g.scopes[grp.scope]
    cache: dict[int, list[np.ndarray]] = {}
    out = np.ones((n, k))
    for m, path in enumerate(grp.paths):
        for op_i, pos in path:
            if op_i not in cache:
                cache[op_i] = input_coefficients(scope.ops[op_i], env, n)
            out[:, m] *= cache[op_i][pos]
    return out


def input_coefficients(op, env: Env, n: int) -> list[np.ndarray]:
    """Real blend weight of each pose input of `op` (n,) — additive inputs count 0 for
    sync and 1 for pruning is decided by the caller (`evaluate`)."""
    k = op.kind
    if k == "dissolve":
        t = np.clip(values(op.factors[0], env, n), 0.0, 1.0)
        return [1.0 - t, t]
    if k == "bilinear":
        s = np.clip(values(op.factors[0], env, n), 0.0, 1.0)
        t = np.clip(values(op.factors[1], env, n), 0.0, 1.0)
        return [(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, s * t]
    if k == "trilinear":
        s, t, u = (np.clip(values(f, env, n), 0.0, 1.0) for f in op.factors)
        out = []
        for c in range(8):
            a = s if c & 1 else 1 - s
            b = t if c & 2 else 1 - t
            d = u if c & 4 else 1 - u
            out.append(a * b * d)
        return out
    if k == "blendspace":
        w = blendspace_weights(op, env, n)
        return [w[:, i] for i in range(w.shape[1])]
    if k == "combine":
        return [np.ones(n)] * len(op.inputs)
    ones = np.ones(n)
    return [ones] + [np.zeros(n)] * (len(op.inputs) - 1)


def blendspace_weights(op: BlendspaceOp, env: Env, n: int) -> np.ndarray:
    """(n, samples) weights of a blendspace at its axes' values (asked for by the sync
    rates here and by the pose phase): a new array the caller owns. Weights at axes that
    read parameters only are kept until a parameter changes (`memo_for`) and handed out
    as copies."""
    memo = memo_for(env, n, op, op.axes)
    if memo is None:
        return _blendspace_weights(op, env, n)
    w = memo.get(op)
    if w is None:
        w = memo[op] = _blendspace_weights(op, env, n)
    return w.copy()


def _blendspace_weights(op: BlendspaceOp, env: Env, n: int) -> np.ndarray:
    if len(op.axes) == 1:      # (n, 1) without np.stack's cost (3 µs); the space only reads it
        coords = values(op.axes[0], env, n)[:, None]
    else:
        coords = np.empty((n, len(op.axes)))
        for d, a in enumerate(op.axes):
            coords[:, d] = values(a, env, n)
    space = op.space
    if env.st.kernels is not None and space.kind in _GRID_KINDS:
        # The compiled backend: one call for a grid space's weights, the same bits
        # (≈ 14 / 28 µs of numpy for a line / a 3 × 3 grid at 100 rows).
        tables = space.__dict__.get("_fast_tables")
        if tables is None:
            tables = fast_module("blendspace").grid_tables(space)
            object.__setattr__(space, "_fast_tables", tables)      # built once per space
        return fast_module("blendspace").grid_weights(tables, coords)
    return space.weights(coords)


_GRID_KINDS = (BlendspaceKind.LINE, BlendspaceKind.GRID2, BlendspaceKind.GRID3)


# -- values of parameters only, kept while the parameters stay -----------------------------------

MEMO_ROWS = 16
"""Sets of at most this many instances keep what depends on parameters only. With few
instances the parameters stay the same for many updates (the host changes them now and
then) and each evaluation is mostly fixed cost: at N = 1 the gait's sync rates and the
two blend spaces' weights (three evaluations of 3–12 µs per update) are then looked up.
A large set changes some instance's parameters nearly every update, so it would only
pay for the copies."""


def memo_for(env: Env, n: int, owner, exprs) -> dict | None:
    """The instance set's memo (`RuntimeState.param_memo`, emptied by
    `parameters_changed`) when what `owner` (a blend space, a transition, the mover)
    computes from `exprs` for `env` can be kept: every row of a small set, and the
    expressions read parameters only — nothing that moves with time (`time_in_state`,
    `phase`). None otherwise."""
    if not env.all_rows or n > MEMO_ROWS:
        return None
    steady = owner.__dict__.get("_reads_parameters_only")
    if steady is None:
        index = env.st.graph.parameters.index
        steady = all(name in index for e in exprs if e is not None for name in e.names)
        object.__setattr__(owner, "_reads_parameters_only", steady)      # decided once per owner
    return getattr(env.st, "param_memo", None) if steady else None


def parameters_changed(st: RuntimeState) -> None:
    """Forget the kept values: every write into `st.params` calls this (`InstanceSet.set`,
    `reset`, `restore`, a state action's `set:`)."""
    memo = getattr(st, "param_memo", None)
    if memo:
        memo.clear()


def reset_players(st: RuntimeState, scope_id: int, rows: np.ndarray, offset: np.ndarray,
                  phase: np.ndarray | None) -> None:
    """Restart the players and sync groups of one scope (not nested machines) for `rows`
    at `offset`: at their `start` time, or at normalised `phase` (a synced transition)."""
    g = st.graph
    scope = g.scopes[scope_id]
    for gid in scope.syncs:
        st.g_phase[gid, rows] = 0.0 if phase is None else phase
    plan = g.advance_plans[scope_id].restart if phase is None else None
    if plan is not None:
        P = plan.players
        key = (P, rows) if isinstance(P, slice) else np.ix_(P, rows)
        st.p_time[key] = plan.times
        st.p_loops[key] = 0
        st.p_done[key] = False
        st.p_rate[key] = 0.0
        st.p_at[key] = offset
        for pid in scope.players:
            delta = st.p_delta.get(pid)
            if delta is not None:
                delta[rows] = 0.0
        return
    for pid in scope.players:
        p = g.players[pid]
        clip = g.clips[p.clip]
        d = clip.duration
        if (phase is not None or p.sync >= 0) and d > 0:
            # Synced players start in phase with their group (phase 0: at the sync offset).
            t = np.mod(clip.sync_offset + (0.0 if phase is None else phase) * d, d)
        else:
            t = min(max(p.start, 0.0), max(d, 0.0))
            if p.end != "loop" and p.start == 0.0 and d > 0 and _plays_backwards(p, st, rows, scope, offset):
                # A non-looping player playing backwards from the default start begins at its
                # end, so it reaches the start (END, hold, stop) as a forward one reaches the end.
                t = np.where(_rate_now(p, st, rows, scope, offset) < 0, d, t)
        st.p_time[pid, rows] = t
        st.p_loops[pid, rows] = 0
        st.p_done[pid, rows] = False
        st.p_rate[pid, rows] = 0.0
        st.p_at[pid, rows] = offset
        delta = st.p_delta.get(pid)
        if delta is not None:
            delta[rows] = 0.0


def _rate_now(p, st: RuntimeState, rows: np.ndarray, scope, offset) -> np.ndarray:
    """The player's rate expression for `rows` at `offset` into the update."""
    return values(p.rate, Env(st, rows, scope.machine, offset=offset), rows.shape[0])


def _plays_backwards(p, st: RuntimeState, rows: np.ndarray, scope, offset) -> bool:
    """Whether any of `rows` starts this player with a negative rate (cheap for constants)."""
    if p.rate.fn is None:
        return p.rate.const is not None and p.rate.const < 0
    return bool((_rate_now(p, st, rows, scope, offset) < 0).any())
