"""Channel masks: which floats and quaternion slots of a rig a mask selects.

A mask is either the name of one of the rig's masks (``rig.masks[name]``, a list of
patterns) or a list of patterns given directly (a combine part's ``mask: [...]``).
Each pattern is a shell-style glob (``*``, ``?``, ``[abc]``; case-sensitive), matched
against:

- joint names: a matching joint selects *all* of its channels (translation, angle and
  scale floats, its quaternion slot);
- channel names: ``hip_l.rx`` or ``*.tx`` select single floats; a quaternion slot is
  named by its joint.

Two extra forms:

- ``JOINT_GLOB/**`` selects the matching joints *and all their descendants*
  (``spine/**`` is the upper body when the arms and head hang below the spine);
- a pattern starting with ``!`` removes what it matches from the selection so far
  (``["*", "!*_l"]``: everything but the left side). Patterns apply in order.

`resolve_mask` returns sorted index arrays; a mask name the rig lacks raises
`GraphError` with code ``unknown-mask`` (with a did-you-mean hint), a mask that selects
nothing raises ``mask-empty`` (the codes of `graphrt.compile.codes`). `check_mask`
returns the same problems as a list of diagnostics instead of raising (validators
report everything at once); `unmatched_patterns` lists patterns that match nothing.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from fnmatch import fnmatchcase
from typing import Sequence

import numpy as np

from .diagnostics import Diagnostic, GraphError
from .rig import Rig

__all__ = ["ResolvedMask", "MaskSpec", "resolve_mask", "check_mask", "unmatched_patterns", "mask_patterns"]

MaskSpec = str | Sequence[str]
DESCENDANTS = "/**"


@dataclass(frozen=True, eq=False)
class ResolvedMask:
    """The channels one mask selects on one rig (sorted, unique indices)."""

    floats: np.ndarray      # (m,) float indices
    quats: np.ndarray       # (n,) quaternion slot indices
    joints: np.ndarray      # (j,) joints selected as a whole (by a joint pattern)
    num_floats: int
    num_quats: int

    @property
    def float_selected(self) -> np.ndarray:
        """(M,) bool: True for the selected floats."""
        out = np.zeros(self.num_floats, dtype=bool)
        out[self.floats] = True
        return out

    @property
    def quat_selected(self) -> np.ndarray:
        """(N,) bool: True for the selected quaternion slots."""
        out = np.zeros(self.num_quats, dtype=bool)
        out[self.quats] = True
        return out

    @property
    def is_empty(self) -> bool:
        return self.floats.size == 0 and self.quats.size == 0


def mask_patterns(rig: Rig, spec: MaskSpec) -> tuple[str, ...]:
    """The patterns of `spec`: the rig's mask of that name, or the given list."""
    if isinstance(spec, str):
        if spec not in rig.masks:
            raise GraphError(_unknown(rig, spec))
        return tuple(rig.masks[spec])
    return tuple(spec)


def _unknown(rig: Rig, name: str) -> Diagnostic:
    known = sorted(rig.masks)
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        hint = f"did you mean {close[0]!r}?"
    elif known:
        hint = "the rig's masks: " + ", ".join(known)
    else:
        hint = "the rig defines no masks; give a list of globs instead, e.g. ['spine*', '*_l']"
    return Diagnostic("unknown-mask", f"mask {name!r} is not one of the rig's masks", hint=hint)


def _empty(spec: MaskSpec) -> Diagnostic:
    shown = spec if isinstance(spec, str) else list(spec)
    return Diagnostic("mask-empty", f"mask {shown!r} selects no channel of the rig",
                      hint="globs match joint names (all their channels) or channel names like 'hip_l.rx'")


class _Channels:
    """Per-rig lookup tables for matching (built once, cached on the rig)."""

    def __init__(self, rig: Rig):
        self.joint_names = rig.joint_names
        self.float_names = rig.float_names
        self.quat_names = rig.quat_names
        n = len(rig.joints)
        self.joint_floats: list[list[int]] = [[] for _ in range(n)]
        self.joint_quats: list[list[int]] = [[] for _ in range(n)]
        for i, ch in enumerate(rig.floats):
            if 0 <= ch.joint < n:
                self.joint_floats[ch.joint].append(i)
        for s, slot in enumerate(rig.quats):
            if 0 <= slot.joint < n:
                self.joint_quats[slot.joint].append(s)
        for j, joint in enumerate(rig.joints):
            for i in (*joint.translation, *joint.euler, *joint.scale):
                if i >= 0 and i not in self.joint_floats[j]:
                    self.joint_floats[j].append(i)
            if joint.quat >= 0 and joint.quat not in self.joint_quats[j]:
                self.joint_quats[j].append(joint.quat)
        self.children: list[list[int]] = [[] for _ in range(n)]
        for j, joint in enumerate(rig.joints):
            if 0 <= joint.parent < n and joint.parent != j:
                self.children[joint.parent].append(j)

    def subtree(self, roots: set[int]) -> set[int]:
        out: set[int] = set()
        stack = list(roots)
        while stack:
            j = stack.pop()
            if j not in out:
                out.add(j)
                stack.extend(self.children[j])
        return out

    def match(self, pattern: str) -> tuple[set[int], set[int], set[int]]:
        """(floats, quats, whole joints) one pattern selects."""
        descend = pattern.endswith(DESCENDANTS)
        glob = pattern[: -len(DESCENDANTS)] if descend else pattern
        joints = {j for j, name in enumerate(self.joint_names) if fnmatchcase(name, glob)}
        if descend:
            joints = self.subtree(joints)
        floats = {i for j in joints for i in self.joint_floats[j]}
        quats = {s for j in joints for s in self.joint_quats[j]}
        if not descend:
            floats |= {i for i, name in enumerate(self.float_names) if fnmatchcase(name, glob)}
            quats |= {s for s, name in enumerate(self.quat_names) if fnmatchcase(name, glob)}
        return floats, quats, joints


def _channels(rig: Rig) -> _Channels:
    cached = rig.__dict__.get("_mask_channels")
    if cached is None:
        cached = _Channels(rig)
        object.__setattr__(rig, "_mask_channels", cached)
    return cached


def _select(rig: Rig, patterns: Sequence[str]) -> ResolvedMask:
    table = _channels(rig)
    floats: set[int] = set()
    quats: set[int] = set()
    joints: set[int] = set()
    for raw in patterns:
        remove = raw.startswith("!")
        f, q, j = table.match(raw[1:] if remove else raw)
        if remove:
            floats -= f
            quats -= q
            joints -= j
        else:
            floats |= f
            quats |= q
            joints |= j

    def arr(s: set[int]) -> np.ndarray:
        return np.array(sorted(s), dtype=np.intp)

    return ResolvedMask(arr(floats), arr(quats), arr(joints), rig.num_floats, rig.num_quats)


def resolve_mask(rig: Rig, spec: MaskSpec) -> ResolvedMask:
    """The float and quaternion indices `spec` selects on `rig` (cached per rig and spec).

    Raises `GraphError` (``unknown-mask`` or ``mask-empty``) for a bad mask.
    """
    key = spec if isinstance(spec, str) else ("\0list",) + tuple(spec)
    cache = rig.__dict__.get("_resolved_masks")
    if cache is None:
        cache = {}
        object.__setattr__(rig, "_resolved_masks", cache)
    if key in cache:
        return cache[key]
    mask = _select(rig, mask_patterns(rig, spec))
    if mask.is_empty:
        raise GraphError(_empty(spec))
    cache[key] = mask
    return mask


def check_mask(rig: Rig, spec: MaskSpec) -> list[Diagnostic]:
    """Problems with `spec` on `rig` as diagnostics (``unknown-mask`` or ``mask-empty``,
    both errors); empty when the mask is fine. For validators, which report everything."""
    if isinstance(spec, str) and spec not in rig.masks:
        return [_unknown(rig, spec)]
    if _select(rig, mask_patterns(rig, spec)).is_empty:
        return [_empty(spec)]
    return []


def unmatched_patterns(rig: Rig, spec: MaskSpec) -> list[str]:
    """The patterns of `spec` that match nothing on their own (likely typos, even when
    the mask as a whole selects something)."""
    table = _channels(rig)
    out = []
    for raw in mask_patterns(rig, spec):
        floats, quats, _ = table.match(raw[1:] if raw.startswith("!") else raw)
        if not floats and not quats:
            out.append(raw)
    return out
