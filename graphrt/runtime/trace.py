"""The transition trace and `explain`: seeing why a machine did (or did not) move.

Every transition an instance set makes is one row of a `TraceLog`: instance, absolute
time, machine, from-state, to-state, the transition's index in its machine, and the
cause (an event, a condition, `play()` from code, or a transition deferred because the
machine already made 8 in that update). `trace()` returns a `Trace` view with arrays
and text formatting; `explain` lists the ways out of a state and what each waits for.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .graph import CompiledGraph
    from .instances import InstanceSet

CAUSE_EVENT, CAUSE_CONDITION, CAUSE_PLAY, CAUSE_DEFERRED = range(4)
CAUSE_NAMES = ("event", "condition", "play", "deferred")

_COLUMNS = (("instance", np.int64), ("time", np.float64), ("machine", np.int32), ("source", np.int32),
            ("target", np.int32), ("transition", np.int32), ("cause", np.int8), ("event", np.int32))


class TraceLog:
    """Growable columns of transitions, appended in batches."""

    def __init__(self, capacity: int = 256):
        self.size = 0
        self.cols = {n: np.empty(capacity, dtype=t) for n, t in _COLUMNS}

    def add(self, instance, time, machine: int, source, target, transition, cause: int, event=-1) -> None:
        instance = np.asarray(instance, dtype=np.int64).reshape(-1)
        k = instance.shape[0]
        if k == 0:
            return
        need = self.size + k
        cap = len(self.cols["instance"])
        if need > cap:
            cap = max(need, 2 * cap)
            for n, t in _COLUMNS:
                new = np.empty(cap, dtype=t)
                new[: self.size] = self.cols[n][: self.size]
                self.cols[n] = new
        s, e = self.size, need
        for n, v in (("instance", instance), ("time", time), ("machine", machine), ("source", source),
                     ("target", target), ("transition", transition), ("cause", cause), ("event", event)):
            self.cols[n][s:e] = v
        self.size = e

    def copy(self) -> "TraceLog":
        out = TraceLog(max(1, self.size))
        out.size = self.size
        for n in self.cols:
            out.cols[n][: self.size] = self.cols[n][: self.size]
        return out

    def truncate(self, size: int) -> None:
        self.size = min(self.size, size)


@dataclass
class Trace:
    """Transitions in time order. Columns: `instance`, `time`, `machine` (index into
    `graph.machines`), `source`, `target` (state indices), `transition` (index in the
    machine's `transitions`, -1 for `play()`), `cause` (`CAUSE_NAMES` index), `event`
    (event id for event-caused rows, else -1)."""

    graph: "CompiledGraph"
    instance: np.ndarray
    time: np.ndarray
    machine: np.ndarray
    source: np.ndarray
    target: np.ndarray
    transition: np.ndarray
    cause: np.ndarray
    event: np.ndarray

    @classmethod
    def from_log(cls, graph: "CompiledGraph", log: TraceLog) -> "Trace":
        c = {n: log.cols[n][: log.size].copy() for n in log.cols}
        order = np.lexsort((np.arange(log.size), c["instance"], c["time"]))
        return cls(graph, **{n: v[order] for n, v in c.items()})

    def __len__(self) -> int:
        return int(self.instance.shape[0])

    def for_instance(self, i: int) -> "Trace":
        return self._select(self.instance == i)

    def for_machine(self, path: str) -> "Trace":
        return self._select(self.machine == self.graph.machine(path).index)

    def _select(self, mask) -> "Trace":
        return Trace(self.graph, *(getattr(self, n)[mask] for n in
                                   ("instance", "time", "machine", "source", "target", "transition",
                                    "cause", "event")))

    def records(self) -> list[dict]:
        """Rows as dicts: instance, time, machine (path), from, to, cause (text)."""
        out = []
        for r in range(len(self)):
            mach = self.graph.machines[int(self.machine[r])]
            out.append({
                "instance": int(self.instance[r]), "time": float(self.time[r]), "machine": mach.path,
                "from": mach.states[int(self.source[r])].name if self.source[r] >= 0 else None,
                "to": mach.states[int(self.target[r])].name,
                "cause": self._cause_text(r, mach)})
        return out

    def _cause_text(self, r: int, mach) -> str:
        cause = int(self.cause[r])
        if cause == CAUSE_EVENT or (cause == CAUSE_DEFERRED and self.event[r] >= 0):
            text = f"event {self.graph.events[int(self.event[r])]}"
        elif cause == CAUSE_CONDITION:
            text = f"when {mach.transitions[int(self.transition[r])].when.text}"
        elif cause == CAUSE_PLAY:
            text = "play()"
        else:
            text = "condition"
        return text + (" (deferred: 8 transitions this update)" if cause == CAUSE_DEFERRED else "")

    def format(self, limit: int | None = None) -> str:
        """One line per transition: ``t=1.2500 #0 main: stand -> stand2crouch (event JUMP_PRESS)``."""
        lines = []
        for rec in self.records()[:limit]:
            lines.append(f"t={rec['time']:.4f} #{rec['instance']} {rec['machine']}: "
                         f"{rec['from']} -> {rec['to']} ({rec['cause']})")
        return "\n".join(lines)


def explain(graph: "CompiledGraph", state: str, machine: str | None = None,
            instances: "InstanceSet | None" = None, instance: int = 0) -> list[dict]:
    """The transitions leaving `state` and what each waits for.

    `state` is a state name or ``MACHINE_PATH/STATE`` (e.g. ``main/air/float``);
    `machine` picks the machine when the name alone is ambiguous. With `instances`,
    each row also says, for `instance`, whether it is in that state now, how often the
    awaited event has arrived so far and the condition's current value.
    """
    mach, si = _find_state(graph, state, machine)
    rows = _ways_out(graph, mach, si, instances, instance, outer=False)
    # An event the innermost machine does not take bubbles outward: the enclosing
    # machines' ways out of the states holding this one also take the character out.
    for mi, ai in reversed(mach.ancestors):
        rows += _ways_out(graph, graph.machines[mi], ai, instances, instance, outer=True)
    return rows


def _ways_out(graph: "CompiledGraph", mach, si: int, instances, instance: int, *, outer: bool) -> list[dict]:
    rows = []
    cands = [t for t in mach.transitions if t.source == si] + \
            [t for t in mach.transitions if t.source == -1 and t.target != si]
    for t in cands:
        scope = "local" if t.source == si else "global (*)"
        row = {"machine": mach.path, "state": mach.states[si].name, "transition": t.text,
               "scope": f"outer {scope}" if outer else scope,
               "to": mach.states[t.target].name,
               "event": graph.events[t.event] if t.event >= 0 else None,
               "when": t.when.text if t.when is not None else None, "fade": t.fade}
        if instances is not None:
            row["current"] = bool(instances._machine_current(mach.index, instance) == si)
            if t.event >= 0:
                row["event_arrivals"] = int(instances._event_counts[t.event, instance])
            if t.when is not None:
                row["condition_now"] = bool(instances._condition_value(mach.index, t.when, instance))
        rows.append(row)
    return rows


def format_explain(rows: Sequence[dict]) -> str:
    if not rows:
        return "no transitions leave this state (it is final or a dead end)"
    head = f"ways out of {rows[0]['machine']}/{rows[0]['state']} (first match wins, in this order):"
    lines = [head]
    for i, r in enumerate(rows, 1):
        wait = []
        if r["event"]:
            wait.append(f"event {r['event']}")
        if r["when"]:
            wait.append(f"condition `{r['when']}`")
        to = r["to"] if r["machine"] == rows[0]["machine"] else f"{r['machine']}/{r['to']}"
        line = f"  {i}. {r['scope']:<16} -> {to:<16} waits for {' and '.join(wait)}"
        if r["fade"]:
            line += f", fade {r['fade']:g}s"
        facts = []
        if "event_arrivals" in r:
            # Counted per instance over the whole run, whoever sent it (an END from any
            # state or nested machine counts: review R6 C8).
            facts.append(f"{r['event']} arrived {r['event_arrivals']}x from any source")
        if "condition_now" in r:
            facts.append(f"condition is {'true' if r['condition_now'] else 'false'} now")
        if facts:
            line += "  [" + "; ".join(facts) + "]"
        lines.append(line)
    return "\n".join(lines)


def _find_state(graph: "CompiledGraph", state: str, machine: str | None):
    if machine is not None:
        mach = graph.machine(machine)
        return mach, mach.state_index(state)
    if "/" in state:
        mpath, _, sname = state.rpartition("/")
        if mpath in graph.machine_index:
            mach = graph.machine(mpath)
            return mach, mach.state_index(sname)
    hits = [(mc, i) for mc in graph.machines for i, s in enumerate(mc.states) if s.name == state]
    if not hits:
        raise KeyError(f"no state {state!r} in any machine")
    return hits[0]
