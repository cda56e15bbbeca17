"""A frame's events as arrays: what the machines consume and what the host sees.

During an update every event — sent by the host, raised by a player (END, markers,
clip events), sent by a state action, raised by the mover, or a state being entered or
left — is one row of an `EventLog`: instance, offset within the update, event id, the
scope that raised it, its kind and source, and a status. Rows are appended in batches
(numpy arrays, never one Python object per event), so 10,000 instances cost a few array
appends per frame.

After the update the rows the host should see become a `FrameEvents` (columns as
arrays, absolute times) and subscribed callbacks get their slices.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

# Row kinds.
EXTERNAL, PLAYER, ACTION, MOVER, ENTER, EXIT, DEFERRED, FINAL = range(8)
# FINAL: the END a state sends when its nested machine reached a `final` state.
KIND_NAMES = ("external", "clip", "action", "mover", "enter", "exit", "deferred", "final")

# Row status while the machines process the log.
PENDING, DONE, PASSIVE, DROPPED = range(4)

_COLUMNS = (("inst", np.int64), ("time", np.float64), ("event", np.int32), ("scope", np.int32),
            ("kind", np.int8), ("source", np.int32), ("state", np.int32), ("status", np.int8),
            ("tree", np.int32))


class EventLog:
    """Growable columns of the current update's events; row order = sequence number."""

    def __init__(self, capacity: int = 256):
        self.size = 0
        self.cols: dict[str, np.ndarray] = {n: np.empty(capacity, dtype=t) for n, t in _COLUMNS}

    def clear(self) -> None:
        self.size = 0

    def _grow(self, extra: int) -> None:
        need = self.size + extra
        cap = len(self.cols["inst"])
        if need <= cap:
            return
        cap = max(need, 2 * cap)
        for name, dtype in _COLUMNS:
            new = np.empty(cap, dtype=dtype)
            new[: self.size] = self.cols[name][: self.size]
            self.cols[name] = new

    def add(self, inst, time, event, *, scope: int | np.ndarray = 0, kind: int, source=-1, state=-1,
            status: int | np.ndarray = PENDING, tree: int | np.ndarray = -1) -> None:
        """Append rows; every argument broadcasts against `inst`."""
        inst = np.asarray(inst, dtype=np.int64).reshape(-1)
        k = inst.shape[0]
        if k == 0:
            return
        self._grow(k)
        s, e = self.size, self.size + k
        c = self.cols
        c["inst"][s:e] = inst
        c["time"][s:e] = time
        c["event"][s:e] = event
        c["scope"][s:e] = scope
        c["kind"][s:e] = kind
        c["source"][s:e] = source
        c["state"][s:e] = state
        c["status"][s:e] = status
        c["tree"][s:e] = tree
        self.size = e

    def col(self, name: str) -> np.ndarray:
        """A view of one column over the filled rows."""
        return self.cols[name][: self.size]


@dataclass
class FrameEvents:
    """The events of one update, one row per (instance, event), sorted by instance
    then time. Columns are plain arrays:

    - `instance` (int), `time` (absolute seconds), `offset` (seconds since the update's
      start), `event` (event id, -1 for state enter/exit rows), `kind` (`KIND_NAMES`
      index: external, clip, action, mover, enter, exit, deferred), `source` (player
      index for clip events, machine index for action/enter/exit rows, -1 otherwise),
      `state` (state index for enter/exit rows, else -1).

    `names` gives the event name of each row (for enter/exit rows the state's name).
    """

    instance: np.ndarray
    time: np.ndarray
    offset: np.ndarray
    event: np.ndarray
    kind: np.ndarray
    source: np.ndarray
    state: np.ndarray
    event_names: Sequence[str]
    state_names: Callable[[int, int], str]

    def __len__(self) -> int:
        return int(self.instance.shape[0])

    @property
    def names(self) -> np.ndarray:
        """Event name per row (state name for enter/exit rows), dtype <U."""
        if len(self) == 0:
            return np.empty(0, dtype="<U1")
        table = np.asarray(list(self.event_names) + [""])
        out = table[self.event]
        special = self.event < 0
        if special.any():
            out = out.astype(object)
            for r in np.flatnonzero(special):
                out[r] = self.state_names(int(self.source[r]), int(self.state[r]))
            out = out.astype(str)
        return out

    def select(self, mask: np.ndarray) -> "FrameEvents":
        return FrameEvents(self.instance[mask], self.time[mask], self.offset[mask], self.event[mask],
                           self.kind[mask], self.source[mask], self.state[mask], self.event_names,
                           self.state_names)

    def of(self, name: str) -> "FrameEvents":
        """Rows of the event called `name` (not enter/exit rows)."""
        try:
            eid = list(self.event_names).index(name)
        except ValueError:
            return self.select(np.zeros(len(self), dtype=bool))
        return self.select(self.event == eid)

    def for_instance(self, i: int) -> "FrameEvents":
        return self.select(self.instance == i)

    def records(self) -> list[dict]:
        """Rows as dicts (for printing and JSON; not for hot paths)."""
        names = self.names
        return [{"instance": int(self.instance[r]), "time": float(self.time[r]), "event": str(names[r]),
                 "kind": KIND_NAMES[int(self.kind[r])]} for r in range(len(self))]

    @classmethod
    def empty(cls, event_names: Sequence[str], state_names) -> "FrameEvents":
        z = np.empty(0, dtype=np.int64)
        return cls(z, np.empty(0), np.empty(0), np.empty(0, np.int32), np.empty(0, np.int8),
                   np.empty(0, np.int32), np.empty(0, np.int32), event_names, state_names)


def frame_events(log: EventLog, t0: float, event_names: Sequence[str], state_names) -> FrameEvents:
    """The host-visible rows of `log` (not dropped, first copy of broadcast rows)."""
    if log.size == 0:
        return FrameEvents.empty(event_names, state_names)
    keep = (log.col("status") != DROPPED) & (log.col("tree") <= 0)
    idx = np.flatnonzero(keep)
    c = log.cols
    inst = c["inst"][idx]
    off = c["time"][idx]
    order = np.lexsort((idx, off, inst))
    # Gathers by index are new arrays already: the frame owns them without copies.
    idx = idx[order]
    off = off[order]
    return FrameEvents(inst[order], t0 + off, off, c["event"][idx], c["kind"][idx], c["source"][idx],
                       c["state"][idx], event_names, state_names)
