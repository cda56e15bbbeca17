"""State machines at run time: events, conditions, transitions, fades — per instance,
in batches.

Each machine's current state is an int array over the instances (`RuntimeState.cur`);
everything below works on index arrays of instances grouped by state or by
transition, never on one instance at a time.

One update (driven by `InstanceSet.update`):

1. `start_conditions`: `when` transitions are checked at the start of the update
   (outer machines first), with `time_in_state` and `phase` as they stand.
2. `advance.advance_scope(root)`: every live player advances over the whole update,
   appending its END / marker / clip events at their exact offsets to the `EventLog`
   (where the host's `send()` rows and the previous update's mover events already wait).
3. `process_events`: rounds over the pending rows in (instance, time, sequence) order.
   Each round finds, per instance, the first row that fires a transition and fires it
   at that row's offset T (`fire`): the source's `on_exit` and the target's `on_enter`
   run at once, events the left state raised after T are dropped (or, when it keeps
   playing as a fade's source, kept for the host only), the target's players restart at
   T, its `when` transitions are checked again at T, and its players advance over the
   rest of the update — so time carries over and END chains do not depend on the frame
   rate. Rows before the firing one fired nothing; later rows wait for the next round.
4. `end_of_update`: time in state, fade progress, event counters.

Delivery: a row raised in scope X (a player's scope, or the root for host, action and
mover events) is offered to the live machines inside X (deepest first), then to the
machines enclosing X, innermost first; the first machine with a matching transition
from its current state takes it (local transitions before global ones, then document
order; a transition with `on` and `when` matches only when its condition holds).
Host-level rows are offered to every top-level machine tree separately. A machine that
already made `MAX_TRANSITIONS` transitions in this update defers the row: it is traced
and sent again at the start of the next update.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .advance import EVERY, advance_scope, distinct, memo_for, parameters_changed, reset_players, split
from .events import ACTION, DONE, DROPPED, ENTER, EXIT, FINAL, PASSIVE, PENDING
from .schedule import Action, Machine, Scope
from .state import MAX_TRANSITIONS, NO_SOURCE, SNAPSHOT, Env, RuntimeState, state_phase, values
from .trace import CAUSE_CONDITION, CAUSE_DEFERRED, CAUSE_EVENT, CAUSE_PLAY

_CURVES = {"linear": 0, "smoothstep": 1}
FADE_CURVES = tuple(_CURVES)
"""The fade curves a transition or `play` may name."""
_MAX_ROUNDS = 10_000


@dataclass(frozen=True, eq=False)
class Delivery:
    """Static routing tables of a compiled graph (built once per graph).

    `order`: machines in delivery order (deepest first, then document order);
    `down[X, m]`: machine m takes rows raised in scope X (inside X or enclosing X);
    `up[X, m]`: m encloses X (rows from a finished nested machine go up only);
    `subtree[X, Y]`: scope Y is X or below it; `children[(m, s)]`: machines whose
    innermost enclosing state is state s of machine m; `encloses[m]`: m has such
    children; `trees`: number of top-level machine trees."""

    order: tuple[int, ...]
    down: np.ndarray
    up: np.ndarray
    subtree: np.ndarray
    children: dict
    trees: int
    by_depth: tuple[int, ...]
    encloses: tuple[bool, ...]


def build_delivery(scopes: tuple[Scope, ...], machines: tuple[Machine, ...]) -> Delivery:
    S, Mn = len(scopes), len(machines)
    subtree = np.zeros((S, S), dtype=bool)
    for y in range(S):
        x = y
        while x >= 0:
            subtree[x, y] = True
            x = scopes[x].parent
    # Scopes enclosed by machine m: the bodies of its states and everything below them.
    enclosed = np.zeros((Mn, S), dtype=bool)
    for mc in machines:
        for st in mc.states:
            enclosed[mc.index] |= subtree[st.body]
    inside = np.zeros((S, Mn), dtype=bool)
    for mc in machines:
        inside[:, mc.index] = subtree[:, mc.scope]
    up = enclosed.T.copy()
    down = inside | up
    order = tuple(sorted(range(Mn), key=lambda i: (-machines[i].depth, i)))
    by_depth = tuple(sorted(range(Mn), key=lambda i: (machines[i].depth, i)))
    children: dict[tuple[int, int], list[int]] = {}
    for mc in machines:
        if mc.ancestors:
            children.setdefault(mc.ancestors[-1], []).append(mc.index)
    trees = len({mc.tree for mc in machines})
    encloses = tuple(any(m == mc.index for m, _ in children) for mc in machines)
    return Delivery(order, down, up, subtree, {k: tuple(v) for k, v in children.items()}, trees, by_depth,
                    encloses)


# -- host-level rows ------------------------------------------------------------------------

def add_broadcast(st: RuntimeState, inst: np.ndarray, time, event: int, kind: int, source: int = -1) -> None:
    """Rows offered to every machine tree (host sends, actions, mover events)."""
    trees = st.graph.delivery.trees
    if trees <= 1:
        st.log.add(inst, time, event, scope=0, kind=kind, source=source)
    else:
        for t in range(trees):
            st.log.add(inst, time, event, scope=0, kind=kind, source=source, tree=t)


# -- one update -----------------------------------------------------------------------------

def begin_update(st: RuntimeState) -> None:
    st.count_tr[...] = 0
    np.negative(st.tis, out=st.enter_off)
    st.deferred_noted[...] = False


def start_conditions(st: RuntimeState) -> None:
    for mid in st.graph.delivery.by_depth:
        rows = st.machine_live_rows(mid)
        if rows.size:
            check_conditions(st, mid, rows, st.zeros if rows is st.all_idx else np.zeros(rows.shape[0]))


def process_events(st: RuntimeState) -> None:
    log = st.log
    if log.size == 0:
        return
    for _ in range(_MAX_ROUNDS):
        pend = np.flatnonzero(log.col("status") == PENDING)
        if pend.size == 0:
            return
        inst = log.cols["inst"][pend]
        order = np.lexsort((pend, log.cols["time"][pend], inst))
        rows = pend[order]
        inst = inst[order]
        res_m, res_t, deferred = resolve(st, rows)
        firing = (res_t >= 0) & ~deferred
        c = np.cumsum(firing)
        start = np.empty(rows.shape[0], dtype=bool)
        start[0] = True
        start[1:] = inst[1:] != inst[:-1]
        before = c - firing
        base = np.maximum.accumulate(np.where(start, before, 0))
        done = (before - base) == 0
        log.cols["status"][rows[done]] = DONE
        d = done & deferred
        if d.any():
            _defer(st, rows[d], res_m[d], res_t[d])
        fire_now = done & firing
        if not fire_now.any():
            return
        fr = rows[fire_now]
        fm, ft = res_m[fire_now], res_t[fire_now]
        for mid, sel in split(fm):
            r = fr[sel]
            I = log.cols["inst"][r]
            T = log.cols["time"][r]
            fire(st, mid, I, ft[sel], T, CAUSE_EVENT, log.cols["event"][r])
            advance_current(st, mid, I, T)
    raise RuntimeError("state machines did not settle (event loop round limit)")


def end_of_update(st: RuntimeState) -> None:
    dt = st.dt
    np.subtract(dt, st.enter_off, out=st.tis)
    for mc in st.graph.machines:
        if not mc.has_fades:
            continue
        src = st.src[mc.index]
        fading = src != NO_SOURCE
        if fading.any():
            el = st.fade_el[mc.index]
            np.add(el, dt, out=el, where=fading)      # in place: no gather and scatter
            over = fading & (el >= st.fade_dur[mc.index])
            np.copyto(src, NO_SOURCE, where=over)
        pool = st.snapshots[mc.index]
        if pool.in_use:
            pool.release(src == SNAPSHOT)
    log = st.log
    if log.size:
        ok = (log.col("status") != DROPPED) & (log.col("event") >= 0) & (log.col("tree") <= 0)
        np.add.at(st.event_counts, (log.col("event")[ok], log.col("inst")[ok]), 1)


def advance_current(st: RuntimeState, mid: int, inst: np.ndarray, T: np.ndarray) -> None:
    """Advance machine `mid`'s (new) current state for `inst` from offsets T to the end."""
    mach = st.graph.machines[mid]
    for s, sel in split(st.cur[mid, inst]):
        I = inst[sel]
        advance_scope(st, mach.states[s].body, I, T[sel], np.zeros(I.shape[0], dtype=bool))


# -- finding transitions -------------------------------------------------------------------------

def resolve(st: RuntimeState, rows: np.ndarray):
    """For log rows: (machine, transition, deferred) of the transition each would fire."""
    g = st.graph
    D = g.delivery
    c = st.log.cols
    inst, ev, scope = c["inst"][rows], c["event"][rows], c["scope"][rows]
    kind, tree, time = c["kind"][rows], c["tree"][rows], c["time"][rows]
    k = rows.shape[0]
    res_m = np.full(k, -1, dtype=np.int64)
    res_t = np.full(k, -1, dtype=np.int64)
    deferred = np.zeros(k, dtype=bool)
    up_only = kind == FINAL
    for mid in D.order:
        mach = g.machines[mid]
        ok = res_m < 0
        ok &= np.where(up_only, D.up[scope, mid], D.down[scope, mid])
        ok &= (tree < 0) | (tree == mach.tree)
        cand = np.flatnonzero(ok)
        if cand.size == 0:
            continue
        cand = cand[st.machine_live(mid, inst[cand])]
        if cand.size == 0:
            continue
        tr = event_transition(st, mid, inst[cand], ev[cand], time[cand])
        took = tr >= 0
        if not took.any():
            continue
        cand, tr = cand[took], tr[took]
        res_m[cand] = mid
        res_t[cand] = tr
        deferred[cand] = st.count_tr[mid, inst[cand]] >= MAX_TRANSITIONS
    return res_m, res_t, deferred


def event_transition(st: RuntimeState, mid: int, inst: np.ndarray, ev: np.ndarray, time: np.ndarray) -> np.ndarray:
    """First matching transition for event `ev` from each instance's current state, -1 none."""
    mach = st.graph.machines[mid]
    table = mach.on_event
    cur = st.cur[mid, inst]
    out = np.full(inst.shape[0], -1, dtype=np.int64)
    env = Env(st, inst, mid, offset=time)
    for rank in range(table.shape[2]):
        cand = table[cur, ev, rank]
        sel = (out < 0) & (cand >= 0)
        if not sel.any():
            break
        _accept(mach, cand, sel, env, out)
    return out


def when_transition(st: RuntimeState, mid: int, inst: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The first `when` transition whose condition holds from each instance's current
    state at T, -1 none. Rank by rank of `on_when`, each transition of that rank's column
    (`Machine.when_columns`, known at load) takes the open rows that have it as their
    candidate and whose condition holds — evaluated over all the rows, as `_accept`
    does — without finding the candidates of the rows first (bincount, masks, gathers)."""
    mach = st.graph.machines[mid]
    table = mach.on_when
    n = inst.shape[0]
    if n == 1:
        return np.array([_when_one(st, mid, inst, T)], dtype=np.int64)
    cur = st.cur[mid] if inst is st.all_idx else st.cur[mid, inst]
    out = np.full(n, -1, dtype=np.int64)
    env = Env(st, inst, mid, offset=T)
    for rank, column in enumerate(mach.when_columns):
        cand = table[cur, rank]
        if rank:
            still = out < 0
            if not np.count_nonzero(still):
                break
        for t in column:
            hit = cand == t
            if rank:
                hit &= still
            tr = mach.transitions[t]
            if tr.when is not None:
                hit &= values(tr.when, env, n) != 0
            np.copyto(out, t, where=hit)
    return out


def _when_one(st: RuntimeState, mid: int, inst: np.ndarray, T: np.ndarray) -> int:
    """The transition one instance (inst, T: (1,) arrays) takes by its conditions, -1
    none: its state's row of the table walked in Python (the same candidates in the
    same order, each condition evaluated as `_accept` evaluates it) — a handful of
    numpy calls on (1,) arrays fewer. When every candidate's condition reads parameters
    only, the answer is kept until a parameter changes (`advance.memo_for`): an
    instance standing in a state re-decides nothing."""
    mach = st.graph.machines[mid]
    s = int(st.cur[mid, inst[0]])
    candidates = [t for t in mach.on_when[s].tolist() if t >= 0]
    env = Env(st, inst, mid, offset=T)
    memo = _conditions_memo(env, mach, candidates)
    if memo is not None:
        taken = memo.get((mach, s))
        if taken is not None:
            return taken
    taken = -1
    for t in candidates:
        tr = mach.transitions[t]
        if tr.when is None or values(tr.when, env, 1)[0] != 0:
            taken = t
            break
    if memo is not None:
        memo[(mach, s)] = taken
    return taken


def _conditions_memo(env: Env, mach: Machine, candidates: list[int]) -> dict | None:
    """The memo when every candidate's condition reads parameters only (else None)."""
    memo = None
    for t in candidates:
        tr = mach.transitions[t]
        memo = memo_for(env, 1, tr, (tr.when,))
        if memo is None:
            return None
    return memo


def _accept(mach: Machine, cand: np.ndarray, sel: np.ndarray, env: Env, out: np.ndarray) -> None:
    """Set out[r] = cand[r] on selected rows whose transition's condition holds. Each
    candidate's condition is evaluated over all of `env`'s rows (every instance with its
    own offset), not over the rows that have it as a candidate: expressions work value
    by value, so those rows get the same values, and the gathers of rows, offsets and
    parameters per candidate go (`env` is shared by the candidates and ranks)."""
    cs = cand[sel]
    first = int(cs[0])
    one = cs.shape[0] == 1 or (cs == first).all()
    for t in (first,) if one else distinct(cs):
        hit = sel if one else sel & (cand == t)
        tr = mach.transitions[t]
        if tr.when is not None:
            hit = hit & (values(tr.when, env, out.shape[0]) != 0)
        np.copyto(out, t, where=hit)


def check_conditions(st: RuntimeState, mid: int, inst: np.ndarray, T: np.ndarray) -> None:
    """Fire the first true `when` transition of each instance's current state (at T)."""
    mach = st.graph.machines[mid]
    if not mach.has_when:
        return
    if inst.shape[0] == 1:
        # One instance (always at N = 1): most updates nothing fires, decided in Python.
        t = _when_one(st, mid, inst, T)
        if t < 0:
            return
        tr = np.array([t], dtype=np.int64)
    else:
        tr = when_transition(st, mid, inst, T)
    # The firing rows by index (a few of many): the limit test and the gathers on them only.
    fire_rows = np.flatnonzero(tr >= 0)
    if not fire_rows.size:
        return
    limit = st.count_tr[mid, inst[fire_rows]] >= MAX_TRANSITIONS
    if limit.any():
        at = fire_rows[limit]
        new = at[~st.deferred_noted[mid, inst[at]]]
        if new.size:
            i = inst[new]
            st.deferred_noted[mid, i] = True
            targets = np.array([mach.transitions[int(x)].target for x in tr[new]])
            st.trace.add(i, st.t0 + T[new], mid, st.cur[mid, i], targets, tr[new], CAUSE_DEFERRED)
        fire_rows = fire_rows[~limit]
    if fire_rows.size:
        fire(st, mid, inst[fire_rows], tr[fire_rows], T[fire_rows], CAUSE_CONDITION, -1)


def _defer(st: RuntimeState, rows: np.ndarray, mids: np.ndarray, trs: np.ndarray) -> None:
    """Rows a machine at its transition limit could not take: trace, resend next update."""
    c = st.log.cols
    for r, mid, t in zip(rows, mids, trs):
        mach = st.graph.machines[int(mid)]
        i = c["inst"][r]
        st.trace.add(i, st.t0 + c["time"][r], int(mid), st.cur[mid, i], mach.transitions[int(t)].target,
                     int(t), CAUSE_DEFERRED, c["event"][r])
        st.deferred_rows.append((int(c["event"][r]), int(i), int(c["scope"][r]), int(c["kind"][r]),
                                 int(c["tree"][r])))


# -- firing ------------------------------------------------------------------------------

def fire(st: RuntimeState, mid: int, inst: np.ndarray, trs: np.ndarray, T: np.ndarray, cause: int,
         event) -> None:
    """Fire transitions `trs` (indices into the machine's transitions) at offsets T, then
    check the new states' conditions at T (which may fire more, up to the limit)."""
    mach = st.graph.machines[mid]
    per_row = isinstance(event, np.ndarray)      # else one event id (or -1) for every row
    for t, sel in split(trs):
        I, TT = inst[sel], T[sel]
        tr = mach.transitions[t]
        # A local transition is a candidate only in its source state, so every row leaves that.
        old = tr.source if tr.source >= 0 else st.cur[mid, I].copy()
        st.trace.add(I, st.t0 + TT, mid, old, tr.target, t, cause, event[sel] if per_row else event)
        st.count_tr[mid, I] += 1
        phase = state_phase(st, mid, I, TT) if tr.sync else None
        switch(st, mid, I, TT, tr.target, tr.fade, tr.curve, phase, tr.source)
    settle(st, mid, inst, T)


def settle(st: RuntimeState, mid: int, inst: np.ndarray, T: np.ndarray) -> None:
    """Conditions after a transition: the machine's own, then its nested machines'."""
    check_conditions(st, mid, inst, T)
    if not st.graph.delivery.encloses[mid]:
        return
    children = st.graph.delivery.children
    for s, sel in split(st.cur[mid, inst]):
        for child in children.get((mid, s), ()):
            check_conditions(st, child, inst[sel], T[sel])


def switch(st: RuntimeState, mid: int, I: np.ndarray, T: np.ndarray, target: int, fade: float,
           curve: str, phase: np.ndarray | None, source: int = -1) -> None:
    """Leave the current state and enter `target` at T for instances I (no trace).
    `source`: the state every instance leaves (a local transition's), -1 when they may
    be in different states (a global transition, `play`)."""
    g = st.graph
    mach = g.machines[mid]
    if source >= 0:
        old, leaving = source, [(source, EVERY)]
    else:
        old = st.cur[mid, I].copy()
        leaving = split(old)
    prev_src = st.src[mid, I].copy()
    for s, sel in leaving:
        exit_state(st, mid, I[sel], T[sel], s)
    if fade > 0:
        interrupt = (prev_src != NO_SOURCE) | (old == target)
        new_src = np.where(interrupt, SNAPSHOT, old).astype(np.int32)
        if interrupt.any():
            r = I[interrupt]
            valid = st.out_valid[mid, r]
            rv = r[valid]
            if rv.size:
                floats = st.last_f[mid][rv]
                floats[:, g.layout.mover_columns] = 0.0     # a frozen pose does not travel
                st.snapshots[mid].store(rv, floats, st.last_q[mid][rv])
            # No pose shown yet for this machine on these instances: nothing to fade from.
            ni = np.flatnonzero(interrupt)
            new_src[ni[~valid]] = NO_SOURCE
        st.src[mid, I] = new_src
        st.fade_el[mid, I] = -T
        st.fade_dur[mid, I] = fade
        st.fade_curve[mid, I] = _CURVES.get(curve, 0)
        live = new_src >= 0
    else:
        st.src[mid, I] = NO_SOURCE
        live = None
    # Events the left state raised after T: host-only while it plays on, else dropped.
    for s, sel in leaving:
        _flag(st, I[sel], T[sel], mach.states[s].body, None if live is None else live[sel])
    ps = prev_src >= 0
    if ps.any():
        for s in distinct(prev_src[ps]):
            sel = prev_src == s
            _flag(st, I[sel], T[sel], mach.states[int(s)].body, None)
    _enter(st, mid, I, T, target, phase)


def _flag(st: RuntimeState, I: np.ndarray, T: np.ndarray, body: int, live: np.ndarray | None) -> None:
    """Rows of instances I raised in scope `body` (or below) at or after their T that are
    still open become PASSIVE where `live` (the left state plays on as a fade's source:
    the host still sees them; only PENDING rows) and DROPPED elsewhere (`live` None: on
    every row)."""
    log = st.log
    n = log.size
    if I.size == 0 or n == 0:
        return
    c = log.cols
    status_col = c["status"][:n]
    # The log's open rows from that subtree first: usually none (the rows that made the
    # machine move are done), and then no per-instance maps are built.
    rows = np.flatnonzero(st.graph.delivery.subtree[body][c["scope"][:n]]
                          & ((status_col == PENDING) | (status_col == PASSIVE)))
    if rows.size == 0:
        return
    tmap = np.full(st.count, np.inf)
    tmap[I] = T
    inst = c["inst"][rows]
    rows = rows[c["time"][rows] >= tmap[inst]]
    if live is None:
        status_col[rows] = DROPPED
        return
    lmap = np.zeros(st.count, dtype=bool)
    lmap[I] = live
    on = lmap[c["inst"][rows]]
    passive = rows[on]
    status_col[passive[status_col[passive] == PENDING]] = PASSIVE
    status_col[rows[~on]] = DROPPED


def exit_state(st: RuntimeState, mid: int, I: np.ndarray, T: np.ndarray, s: int) -> None:
    """Leave state s: nested machines' states first (innermost first), then on_exit."""
    g = st.graph
    for child in g.delivery.children.get((mid, s), ()):
        for cs, sel in split(st.cur[child, I]):
            exit_state(st, child, I[sel], T[sel], cs)
        st.src[child, I] = NO_SOURCE
    state = g.machines[mid].states[s]
    if state.on_exit is not None:
        run_action(st, mid, state.on_exit, I, T)
    st.log.add(I, T, -1, scope=0, kind=EXIT, source=mid, state=s, status=DONE)


def enter_state(st: RuntimeState, mid: int, I: np.ndarray, T: np.ndarray, targets: np.ndarray,
                phase: np.ndarray | None) -> None:
    """Enter `targets` (per instance) at T: on_enter, restart players, enter nested machines."""
    for s, sel in split(targets):
        _enter(st, mid, I[sel], T[sel], s, None if phase is None else phase[sel])


def _enter(st: RuntimeState, mid: int, J: np.ndarray, TJ: np.ndarray, s: int, phase: np.ndarray | None) -> None:
    """Enter state `s` at TJ for instances J (`enter_state` for one target)."""
    g = st.graph
    mach = g.machines[mid]
    state = mach.states[s]
    st.cur[mid, J] = s
    st.enter_off[mid, J] = TJ
    # Between updates (`play`, TJ = 0) the next begin_update derives enter_off from tis,
    # so tis must say "just entered" too; within an update end_of_update rewrites it.
    st.tis[mid, J] = -TJ
    st.log.add(J, TJ, -1, scope=0, kind=ENTER, source=mid, state=s, status=DONE)
    if state.on_enter is not None:
        run_action(st, mid, state.on_enter, J, TJ)
    reset_players(st, state.body, J, TJ, phase)
    for child in g.delivery.children.get((mid, s), ()):
        st.src[child, J] = NO_SOURCE
        if state.history:
            enter_state(st, child, J, TJ, st.cur[child, J], None)
        else:
            _enter(st, child, J, TJ, g.machines[child].initial, None)
    if state.final and mach.ancestors:
        st.log.add(J, TJ, g.event_index["END"], scope=mach.scope, kind=FINAL, source=mid)


def run_action(st: RuntimeState, mid: int, action: Action, I: np.ndarray, T: np.ndarray) -> None:
    """on_enter / on_exit: set parameters (clamped to their range), send events, launch."""
    g = st.graph
    if action.sets:
        for pi, expr in action.sets:
            v = values(expr, Env(st, I, mid, offset=T), I.shape[0])
            p = g.parameters
            st.params[pi, I] = np.clip(v, p.minimum[pi], p.maximum[pi])
        parameters_changed(st)
    for e in action.sends:
        add_broadcast(st, I, T, e, ACTION, mid)
    if action.launch is not None:
        v = values(action.launch, Env(st, I, mid, offset=T), I.shape[0])
        st.launch(I, v)


# -- from code ---------------------------------------------------------------------------

def play(st: RuntimeState, mid: int, target: int, fade: float, I: np.ndarray, curve: str = "linear") -> None:
    """Force `target` on instances I now (takes effect from the next update's start)."""
    if I.size == 0:
        return
    T = np.zeros(I.shape[0])
    old = st.cur[mid, I].copy()
    st.trace.add(I, st.time, mid, old, target, -1, CAUSE_PLAY)
    switch(st, mid, I, T, target, fade, curve, None)
