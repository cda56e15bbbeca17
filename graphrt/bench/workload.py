"""The host side of the benchmark: what a game does to the crowd every frame.

Each instance has its own wanted speed, turn, aim and, now and then, a JUMP. Values
change at staggered times (each instance about once every `change_every` frames, not
all together), so at any frame the crowd is spread over idle, locomotion, jump and the
fades between them, as in a real crowd. Everything random is drawn up front from a
seeded generator (`Workload.build`), so a timed loop does no random drawing and two
runs — the batched crowd and the naive per-character loop — see exactly the same
inputs, instance for instance.

Speeds: a fifth of the changes stop the character (speed 0, towards idle), the rest
pick a speed between a slow walk and a run. JUMPs: each frame a character jumps with
probability `jump_rate` (only locomotion takes the event, see the reference graph).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PARAMETERS = ("speed", "turn", "aim_x", "aim_y")


@dataclass(frozen=True, eq=False)
class FrameInput:
    """What the host changes before one update: new values for some instances
    (`rows`, and per parameter the values for those rows), and who jumps."""

    rows: np.ndarray               # (k,) instances whose parameters change
    values: np.ndarray             # (len(PARAMETERS), k)
    jumps: np.ndarray              # (j,) instances sent JUMP


@dataclass(frozen=True, eq=False)
class Workload:
    """Initial parameter values and the per-frame inputs of a run of `frames` frames."""

    count: int
    initial: np.ndarray            # (len(PARAMETERS), count)
    frames: tuple[FrameInput, ...]

    @classmethod
    def build(cls, count: int, frames: int, seed: int = 1, change_every: int = 90,
              jump_rate: float = 0.002) -> "Workload":
        rng = np.random.default_rng(seed)
        initial = _draw(rng, count)
        inputs = []
        for _ in range(frames):
            rows = np.flatnonzero(rng.random(count) < 1.0 / change_every)
            jumps = np.flatnonzero(rng.random(count) < jump_rate)
            inputs.append(FrameInput(rows, _draw(rng, rows.shape[0]), jumps))
        return cls(count, initial, tuple(inputs))


def _draw(rng: np.random.Generator, n: int) -> np.ndarray:
    speed = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(0.8, 3.5, n))
    turn = rng.uniform(-1.0, 1.0, n)
    aim_x = rng.uniform(-1.0, 1.0, n)
    aim_y = rng.uniform(-1.0, 1.0, n)
    return np.stack([speed, turn, aim_x, aim_y])


class CrowdHost:
    """Drives one instance set with a workload (all instances at once)."""

    def __init__(self, crowd, workload: Workload):
        self.crowd = crowd
        self.workload = workload
        self.current = workload.initial.copy()
        for i, name in enumerate(PARAMETERS):
            crowd.set(name, self.current[i])

    def apply(self, k: int) -> None:
        """Set frame k's inputs (k wraps around the workload's frames)."""
        frame = self.workload.frames[k % len(self.workload.frames)]
        if frame.rows.shape[0]:
            self.current[:, frame.rows] = frame.values
            for i, name in enumerate(PARAMETERS):
                self.crowd.set(name, self.current[i])
        if frame.jumps.shape[0]:
            self.crowd.send("JUMP", where=frame.jumps)


class NaiveHost:
    """Drives `count` single-instance sets, one per character, with the same workload:
    the Python loop over characters that the batch design exists to avoid."""

    def __init__(self, crowds: list, workload: Workload):
        self.crowds = crowds
        self.workload = workload
        for i, crowd in enumerate(crowds):
            for p, name in enumerate(PARAMETERS):
                crowd.set(name, float(workload.initial[p, i]))

    def apply(self, k: int) -> None:
        frame = self.workload.frames[k % len(self.workload.frames)]
        for j, i in enumerate(frame.rows):
            crowd = self.crowds[i]
            for p, name in enumerate(PARAMETERS):
                crowd.set(name, float(frame.values[p, j]))
        for i in frame.jumps:
            self.crowds[i].send("JUMP")
