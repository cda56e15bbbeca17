"""Where a frame's time goes: sampling, blending, state machines, players, mover.

`PhaseTimer` measures the share of each phase from outside the runtime: while it is
active it replaces a few runtime functions (module attributes and methods, listed in
`PHASES`) by thin wrappers that time each call with `time.perf_counter`. Timing is
*exclusive*: a wrapped call inside another (a fade's dissolve inside a machine
evaluation) is counted once, in its own phase, and subtracted from the caller's.
Whatever an update spends outside every wrapped function is "graph" (schedule walk,
pruning masks, gathering and scattering rows, frame assembly).

The wrappers cost about a microsecond per call, so shares are measured in a separate
pass from the timed runs (`graphrt.bench.measure`), never during them.

Why from outside: the runtime has no profiling hook yet (docs/performance.md lists the
hook we would like: per-phase counters inside `InstanceSet.update`). Functions that do
not exist in the runtime at hand are skipped, so this module keeps working while the
runtime's internals move.
"""
from __future__ import annotations

import importlib
import time
from contextlib import contextmanager
from typing import Callable, Iterator

PHASE_NAMES = ("sampling", "blending", "machines", "players", "mover", "graph")
"""The phases reported, in table order; "graph" is everything not in another phase."""

# (module, attribute path, phase). An attribute path "Class.method" patches the method.
PHASES: tuple[tuple[str, str, str], ...] = (
    ("graphrt.runtime.graph", "BoundClip.sample", "sampling"),
    ("graphrt.runtime.evaluate", "sample_player", "sampling"),
    ("graphrt.runtime.evaluate", "sample_player_rows", "sampling"),
    ("graphrt.runtime.evaluate", "_sample_placed", "sampling"),     # a clip state into its machine's rows
    *((("graphrt.runtime.blend", name, "blending")) for name in (
        "dissolve", "add", "subtract", "scale", "add_scale", "multilinear", "weighted",
        "combine", "mirror", "clamp", "layered_clip")),     # layered_clip: a lean's clip sampled in its add
    ("graphrt.runtime.evaluate", "blendspace_weights", "blending"),
    # A fused blend space of clips samples its clips inside its kernel: all of it counts
    # as blending (its clips' sampling cannot be told apart from the outside).
    ("graphrt.runtime.evaluate", "_evaluate_fused", "blending"),
    ("graphrt.runtime.evaluate", "pruning_coefficients", "graph"),
    ("graphrt.runtime.instances", "mach.begin_update", "machines"),
    ("graphrt.runtime.instances", "mach.start_conditions", "machines"),
    ("graphrt.runtime.instances", "mach.process_events", "machines"),
    ("graphrt.runtime.instances", "mach.end_of_update", "machines"),
    ("graphrt.runtime.instances", "advance_scope", "players"),
    ("graphrt.runtime.machines", "advance_scope", "players"),
    ("graphrt.runtime.machines", "reset_players", "players"),
    ("graphrt.runtime.instances", "InstanceSet._move", "mover"),
    ("graphrt.runtime.instances", "InstanceSet.update", "graph"),
)


class PhaseTimer:
    """Exclusive wall-clock time per phase while `active()`; see the module docstring."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {name: 0.0 for name in PHASE_NAMES}
        self.calls: dict[str, int] = {name: 0 for name in PHASE_NAMES}
        self._stack: list[float] = []      # child time accumulated per open call

    def reset(self) -> None:
        for name in PHASE_NAMES:
            self.seconds[name] = 0.0
            self.calls[name] = 0

    def shares(self) -> dict[str, float]:
        """Fraction of the measured time per phase (sums to 1; zeros when nothing ran)."""
        total = sum(self.seconds.values())
        return {k: (v / total if total > 0 else 0.0) for k, v in self.seconds.items()}

    def _wrap(self, fn: Callable, phase: str) -> Callable:
        seconds, calls, stack, clock = self.seconds, self.calls, self._stack, time.perf_counter

        def timed(*args, **kwargs):
            stack.append(0.0)
            start = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                elapsed = clock() - start
                children = stack.pop()
                seconds[phase] += elapsed - children
                calls[phase] += 1
                if stack:
                    stack[-1] += elapsed

        timed.__wrapped__ = fn  # type: ignore[attr-defined]
        return timed

    @contextmanager
    def active(self) -> Iterator["PhaseTimer"]:
        """Patch the runtime while the block runs; always restores the originals."""
        undo: list[tuple[object, str, object]] = []
        try:
            for module_name, path, phase in PHASES:
                try:
                    owner: object = importlib.import_module(module_name)
                except ImportError:
                    continue
                *parents, attr = path.split(".")
                for p in parents:
                    owner = getattr(owner, p, None)
                    if owner is None:
                        break
                if owner is None or not hasattr(owner, attr):
                    continue
                original = owner.__dict__[attr] if isinstance(owner, type) else getattr(owner, attr)
                undo.append((owner, attr, original))
                setattr(owner, attr, self._wrap(getattr(owner, attr), phase))
            yield self
        finally:
            for owner, attr, original in reversed(undo):
                setattr(owner, attr, original)
