"""An independent, deliberately naive evaluator of CSE169 channels for the tests.

Written from the course's description, one time at a time, with the Hermite basis in
its matrix form (not the factored form of graphrt.hermite) and cycles unrolled by
repeated shifting (not by floor/mod), so that it shares no code or formula layout with
the implementation it checks.
"""
from __future__ import annotations

import numpy as np

# Hermite basis matrix: [a b c d] = B · [p0 p1 h·m0 h·m1]; value = a u³ + b u² + c u + d.
HERMITE_BASIS = np.array([[2.0, -2.0, 1.0, 1.0],
                          [-3.0, 3.0, -2.0, -1.0],
                          [0.0, 0.0, 1.0, 0.0],
                          [1.0, 0.0, 0.0, 0.0]])


def hermite_value(t: float, t0: float, t1: float, p0: float, p1: float, out0: float, in1: float) -> float:
    """The cubic between keys (t0, p0) and (t1, p1) with slopes out0 and in1 (per second)."""
    h = t1 - t0
    u = (t - t0) / h
    a, b, c, d = HERMITE_BASIS @ np.array([p0, p1, h * out0, h * in1])
    return float(((a * u + b) * u + c) * u + d)


def resolve(times, values, rules):
    """Slopes from tangent rules, straight from the course's rules (see graphrt.formats.anim)."""
    k = len(times)
    tin, tout = [0.0] * k, [0.0] * k
    for i, (rin, rout) in enumerate(rules):
        for side, rule in (("in", rin), ("out", rout)):
            if not isinstance(rule, str):
                slope = float(rule)
            elif k == 1 or rule == "flat":
                slope = 0.0
            else:
                if rule == "smooth" and 0 < i < k - 1:
                    slope = (values[i + 1] - values[i - 1]) / (times[i + 1] - times[i - 1])
                else:  # linear, or smooth at an end key
                    if side == "in":
                        j = i - 1 if i > 0 else 0
                    else:
                        j = i if i < k - 1 else k - 2
                    if rule == "smooth":
                        j = 0 if i == 0 else k - 2
                    slope = (values[j + 1] - values[j]) / (times[j + 1] - times[j])
            (tin if side == "in" else tout)[i] = slope
    return tin, tout


def evaluate(times, values, tin, tout, extrap_in: str, extrap_out: str, t: float) -> float:
    """The channel's value at t, by the course's extrapolation rules."""
    first, last = times[0], times[-1]
    if len(times) == 1:
        if t < first and extrap_in == "linear":
            return values[0] + tin[0] * (t - first)
        if t > last and extrap_out == "linear":
            return values[0] + tout[0] * (t - last)
        return values[0]
    span = last - first
    offset = 0.0
    if t < first or t > last:
        mode = extrap_in if t < first else extrap_out
        if mode == "constant":
            return values[0] if t < first else values[-1]
        if mode == "linear":
            return values[0] + tin[0] * (t - first) if t < first else values[-1] + tout[-1] * (t - last)
        periods = 0
        while t < first:
            t += span
            periods -= 1
        while t >= last:     # lands in [first, last)
            t -= span
            periods += 1
        if mode == "cycle_offset":
            offset = periods * (values[-1] - values[0])
        elif mode == "bounce" and periods % 2:
            t = first + last - t
    for k in range(len(times) - 1):
        if times[k] <= t <= times[k + 1]:
            return offset + hermite_value(t, times[k], times[k + 1], values[k], values[k + 1], tout[k], tin[k + 1])
    raise AssertionError("unreachable")


def read_anim_keys(path) -> list[dict]:
    """The channels of an .anim file read with a plain split (no graphrt code)."""
    words = open(path, newline="").read().replace("{", " { ").replace("}", " } ").split()
    channels = []
    i = 0
    while i < len(words):
        if words[i] == "extrapolate":
            ch = {"in": words[i + 1], "out": words[i + 2]}
            j = words.index("keys", i)
            k = int(words[j + 1])
            rows = [words[j + 3 + 4 * r: j + 7 + 4 * r] for r in range(k)]
            ch["times"] = [float(r[0]) for r in rows]
            ch["values"] = [float(r[1]) for r in rows]
            ch["rules"] = [tuple(w if w in ("flat", "linear", "smooth") else float(w) for w in r[2:]) for r in rows]
            channels.append(ch)
            i = j + 3 + 4 * k
        else:
            i += 1
    return channels
