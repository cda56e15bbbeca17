"""Left/right mirroring of poses: partner tables from names, and the batched mirror itself.

Partners come from names (`partner_name`): ``hip_l``/``hip_r``, ``Hand_L``, ``arm.L``,
``l_hand``, ``L_Foot``, ``CC_Base_L_Thigh``, ``LeftArm``/``RightArm``,
``shoulder_left_1``, CMU's ``LHipJoint``/``RHipJoint`` and ``lhand``/``rhand``. A name pairs
only when its swapped form is also in the rig; overrides win over names.
`with_mirror_tables(rig)` writes the result into the rig (``FloatChannel.mirror`` /
``mirror_sign``, ``QuatSlot.mirror``, ``Rig.joint_mirror``); loaders call it last.

Mirroring reflects across the plane normal to ``rig.mirror_plane`` (default ``"x"``:
the x = 0 plane), in one of two modes (``rig.mirror_mode``):

- ``symmetric_frames`` (CSE169): left and right joint frames are mirror images, so
  local values mirror channel by channel: partners swap, then a translation along the
  plane normal is negated, an angle *about* the normal is kept and the angles about
  the other two axes are negated; a quaternion keeps w and its normal component and
  negates the other two (plane x: ``(w, x, y, z) → (w, x, −y, −z)``).
- ``model_space`` (CMU BVH, glTF): joint frames need not be symmetric. The mirror
  reflects each joint's *world* rotation relative to its rest, ``D = G · G_rest⁻¹``:
  ``D'_i = M · D_partner · M``. With ``C_i = reflect(G_rest,partner)⁻¹ ⊗ G_rest,i``
  this is, per joint and in local terms,
  ``L'_i = A_i ⊗ reflect(L_partner) ⊗ B_i`` with ``A_i = C_parent(i)⁻¹`` and ``B_i = C_i``
  (constants, precomputed), and a translation ``t'_i = R(A_i) · M · t_partner``. It is
  exact when the hierarchy is mirror-symmetric (the partner's parent is the parent's
  partner) and the rest pose is symmetric in positions. Where ``A_i`` and ``B_i`` are
  the identity (all of CMU's BVH, whose rest frames are the model axes) it reduces to
  the channel-by-channel rule. On a rig that is not symmetric at rest (CMU: left and
  right bones of different lengths) the rotations are still mirrored exactly, but no
  pose can put the joints on the reflected positions; the position error is exactly
  the rest offsets' asymmetry carried along the chain by the mirrored rotations (about
  2 % of the rig's size on CMU captures; docs/poses-rigs-clips.md, "The limit").

`rest_asymmetry(rig)` measures how far each rest joint is from its partner's reflected
position, and `check_rest_symmetry(rig)` turns a large one into a warning that says where
it starts (e.g. a BVH whose all-zero pose is not its bind pose: 002_03's face).

`MirrorTable` holds the precomputed arrays; `MirrorTable.apply` mirrors a batch with one
gather per array plus, in model space, two quaternion products over the slots that
need them. Mirroring twice gives the pose back (Euler angles through the quaternion
route come back in `graphrt.quat.to_euler`'s ranges, i.e. the same rotation).
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np

from . import quat as Q
from .diagnostics import Diagnostic, Severity
from .kinematics import layout
from .pose import Pose
from .rig import FloatChannel, FloatKind, MirrorMode, QuatSlot, Rig

__all__ = [
    "side_swaps", "partner_name", "channel_sign", "reflect_signs", "reflect",
    "joint_partners", "with_mirror_tables", "MirrorTable", "EulerBlock", "TranslationBlock",
    "mirror_table", "mirror_pose", "rest_asymmetry", "check_rest_symmetry",
]

_AXES = "xyz"

# -- names --------------------------------------------------------------------------------

_WORD = re.compile(r"Left|Right|left|right|LEFT|RIGHT")
_WORD_SWAP = {"Left": "Right", "Right": "Left", "left": "right", "right": "left",
              "LEFT": "RIGHT", "RIGHT": "LEFT"}
# A lone side letter between delimiters: hip_l, arm.L, l_hand, L_Foot, CC_Base_R_Thigh, hip_l01.
_LETTER = re.compile(r"(?:(?<=^)|(?<=[._\-\s:|]))([lLrR])(?=$|[._\-\s:|0-9])")
# A capital side letter glued to a capitalised word: LHipJoint, RThumb, mixamo:LArm.
_CAPITAL = re.compile(r"(?:(?<=^)|(?<=[._\-\s:|]))([LR])(?=[A-Z][a-z])")
# A lowercase side letter glued to a lowercase word at the start: lhand, rhumerus.
_LOWER = re.compile(r"^([lr])(?=[a-z])")
_LETTER_SWAP = {"l": "r", "r": "l", "L": "R", "R": "L"}


def side_swaps(name: str) -> list[str]:
    """Candidate partner names of `name`, most specific rule first (may be empty)."""
    out: list[str] = []
    for pattern, table in ((_WORD, _WORD_SWAP), (_LETTER, _LETTER_SWAP),
                           (_CAPITAL, _LETTER_SWAP), (_LOWER, _LETTER_SWAP)):
        swapped = pattern.sub(lambda m: table[m.group(0)], name)
        if swapped != name and swapped not in out:
            out.append(swapped)
    return out


# A trailing node number that exporters append per node (Fox: b_LeftLeg01_015 / b_RightLeg01_019).
_SERIAL = re.compile(r"_\d+$")


def partner_name(name: str, names: Iterable[str]) -> str | None:
    """The mirror partner of `name` among `names` by the naming rules, or None.

    When no swapped name exists as such, a trailing ``_<number>`` is ignored on both
    sides, provided exactly one name fits (``b_LeftLeg01_015`` ↔ ``b_RightLeg01_019``).
    """
    pool = names if isinstance(names, (set, frozenset, dict)) else set(names)
    for candidate in side_swaps(name):
        if candidate in pool:
            return candidate
    if _SERIAL.search(name):
        for candidate in side_swaps(_SERIAL.sub("", name)):
            fits = [n for n in pool if _SERIAL.sub("", n) == candidate and n != name]
            if len(fits) == 1:
                return fits[0]
    return None


# -- reflection rules ---------------------------------------------------------------------

def _plane_axis(plane: str) -> int:
    plane = plane.lower()
    if plane not in ("x", "y", "z"):
        raise ValueError(f"mirror_plane must be 'x', 'y' or 'z' (the plane's normal axis), got {plane!r}")
    return _AXES.index(plane)


def channel_sign(kind: FloatKind | str, axis: str | None, plane: str = "x") -> float:
    """The factor a float gets when mirrored across the plane normal to `plane`.

    A translation along the normal flips; an angle about the normal is kept, about the
    other two axes flips; scale and scalar channels keep their sign.
    """
    kind = FloatKind(kind)
    if axis is None or kind not in (FloatKind.TRANSLATION, FloatKind.ANGLE):
        return 1.0
    along_normal = axis.lower() == plane.lower()
    if kind is FloatKind.TRANSLATION:
        return -1.0 if along_normal else 1.0
    return 1.0 if along_normal else -1.0


def reflect_signs(plane: str = "x") -> np.ndarray:
    """(4,) factors that reflect a quaternion's rotation across the plane: ``M R M``."""
    signs = np.array([1.0, -1.0, -1.0, -1.0])
    signs[1 + _plane_axis(plane)] = 1.0
    return signs


def reflect(q: np.ndarray, plane: str = "x") -> np.ndarray:
    """Quaternions of the reflected rotations ``M R M`` (``M`` = reflection across the plane)."""
    q = np.asarray(q)
    return q * reflect_signs(plane).astype(q.dtype)


# -- partner tables -----------------------------------------------------------------------

def _split_channel(name: str) -> tuple[str, str]:
    joint, dot, suffix = name.rpartition(".")
    return (joint, suffix) if dot else ("", name)


def _pair(table: list[int], i: int, j: int) -> None:
    table[i] = j
    table[j] = i


def _partners(names: list[str], fixed: Mapping[str, str | None]) -> list[int]:
    """A symmetric partner index per name: overrides first, then the naming rules."""
    index = {n: i for i, n in enumerate(names)}
    table = [-1] * len(names)
    for a, b in fixed.items():
        if a not in index:
            continue
        i = index[a]
        if b is None or b == a:
            table[i] = i
        elif b in index:
            _pair(table, i, index[b])
    for i, name in enumerate(names):
        if table[i] >= 0:
            continue
        other = partner_name(name, index)
        j = index[other] if other is not None else i
        if table[j] < 0 or j == i:
            _pair(table, i, j)
        else:
            table[i] = i
    return table


def joint_partners(rig: Rig, overrides: Mapping[str, str | None] | None = None) -> np.ndarray:
    """(J,) mirror partner of every joint (itself when none), by overrides then names."""
    return np.array(_partners(rig.joint_names, dict(overrides or {})), dtype=np.intp)


def with_mirror_tables(rig: Rig, overrides: Mapping[str, str | None] | None = None, *,
                       signs: Mapping[str, float] | None = None) -> Rig:
    """A copy of `rig` with its mirror tables filled from names and overrides.

    `overrides` maps a joint, float or quaternion-slot name to its partner's name (both
    directions are set) or to None (mirrors onto itself). A float follows its joint's
    partner (``hip_l.rx`` ↔ ``hip_r.rx``) unless it is named in `overrides` itself;
    floats without a joint pair by their own names. `signs` overrides the default sign
    of a float (the reflection rule of `channel_sign`) and is applied to its partner too.
    Loaders call this last; the rest of the rig is unchanged.
    """
    overrides = dict(overrides or {})
    signs = dict(signs or {})
    plane = rig.mirror_plane
    jp = joint_partners(rig, overrides)

    fnames = rig.float_names
    f_index = {n: i for i, n in enumerate(fnames)}
    ftable = [-1] * len(fnames)
    for a, b in overrides.items():
        if a in f_index:
            if b is None or b == a:
                ftable[f_index[a]] = f_index[a]
            elif b in f_index:
                _pair(ftable, f_index[a], f_index[b])
    for i, ch in enumerate(rig.floats):
        if ftable[i] >= 0:
            continue
        j = i
        if 0 <= ch.joint < len(jp):
            _, suffix = _split_channel(ch.name)
            partner_joint = rig.joints[jp[ch.joint]].name
            j = f_index.get(f"{partner_joint}.{suffix}", i)
        if j == i:
            other = partner_name(ch.name, f_index)
            j = f_index[other] if other is not None else i
        if ftable[j] < 0 or j == i:
            _pair(ftable, i, j)
        else:
            ftable[i] = i
    fsign = [channel_sign(ch.kind, ch.axis, plane) for ch in rig.floats]
    for name, value in signs.items():
        if name in f_index:
            i = f_index[name]
            fsign[i] = fsign[ftable[i]] = float(value)
    floats = tuple(dataclasses.replace(ch, mirror=ftable[i], mirror_sign=fsign[i]) for i, ch in enumerate(rig.floats))

    qnames = rig.quat_names
    q_index = {n: i for i, n in enumerate(qnames)}
    slot_of_joint = {j.quat: i for i, j in enumerate(rig.joints) if j.quat >= 0}
    qtable = [-1] * len(qnames)
    for a, b in overrides.items():
        if a in q_index and a not in rig._joint_lookup:
            if b is None or b == a:
                qtable[q_index[a]] = q_index[a]
            elif b in q_index:
                _pair(qtable, q_index[a], q_index[b])
    for s, slot in enumerate(rig.quats):
        if qtable[s] >= 0:
            continue
        joint = slot.joint if slot.joint >= 0 else slot_of_joint.get(s, -1)
        t = s
        if 0 <= joint < len(jp):
            t = rig.joints[jp[joint]].quat
            if t < 0:
                t = s
        if t == s:
            other = partner_name(slot.name, q_index)
            t = q_index[other] if other is not None else s
        if qtable[t] < 0 or t == s:
            _pair(qtable, s, t)
        else:
            qtable[s] = s
    quats = tuple(dataclasses.replace(q, mirror=qtable[i]) for i, q in enumerate(rig.quats))
    return dataclasses.replace(rig, floats=floats, quats=quats, joint_mirror=tuple(int(p) for p in jp))


def _filled(rig: Rig) -> Rig:
    """`rig` itself when its mirror tables are filled, else a filled copy (by names)."""
    complete = (len(rig.joint_mirror) == len(rig.joints)
                and all(f.mirror >= 0 for f in rig.floats)
                and all(q.mirror >= 0 for q in rig.quats))
    return rig if complete else with_mirror_tables(rig)


# -- the table the runtime applies --------------------------------------------------------

@dataclass(frozen=True, eq=False)
class EulerBlock:
    """Euler joints mirrored through quaternions (model space, non-trivial rest frames):
    ``floats[:, dst] = to_euler(pre ⊗ reflect(from_euler(floats[:, src], src_order)) ⊗ post, dst_order)``."""

    src_order: str
    dst_order: str
    src: np.ndarray     # (G, 3)
    dst: np.ndarray     # (G, 3)
    pre: np.ndarray     # (G, 4)
    post: np.ndarray    # (G, 4)


@dataclass(frozen=True, eq=False)
class TranslationBlock:
    """Joint translations that mix axes when mirrored: ``t'[dst] = matrix @ t[src]``.

    ``src`` / ``dst`` are float indices per axis (-1: that axis is not a float; the
    source then uses ``src_default``, the partner's offset, and the result is dropped).
    """

    src: np.ndarray          # (G, 3)
    dst: np.ndarray          # (G, 3)
    src_default: np.ndarray  # (G, 3)
    matrix: np.ndarray       # (G, 3, 3)


@dataclass(frozen=True, eq=False)
class MirrorTable:
    """Precomputed arrays for mirroring poses of one rig (see the module docstring).

    Apply: ``floats' = floats[:, float_source] * float_sign``;
    ``quats' = quats[:, quat_source] * reflect``; then for the slots `quat_general`:
    ``quats'[:, g] = quat_pre ⊗ quats'[:, g] ⊗ quat_post``; then the Euler and translation
    blocks overwrite their floats.
    """

    float_source: np.ndarray      # (M,) partner float of each float
    float_sign: np.ndarray        # (M,)
    quat_source: np.ndarray       # (N,) partner slot of each slot
    reflect: np.ndarray           # (4,) reflect_signs(rig.mirror_plane)
    quat_general: np.ndarray      # (G,) slots that need the rest-frame correction
    quat_pre: np.ndarray          # (G, 4) A_i
    quat_post: np.ndarray         # (G, 4) B_i
    euler_blocks: tuple[EulerBlock, ...] = ()
    translation_blocks: tuple[TranslationBlock, ...] = ()

    @property
    def is_signed_permutation(self) -> bool:
        """True when the mirror is only partner swaps and sign flips (no quaternion products)."""
        return not (self.quat_general.size or self.euler_blocks or self.translation_blocks)

    def apply(self, pose: Pose) -> Pose:
        """The mirrored batch (a new Pose; the input is not modified)."""
        dtype = pose.floats.dtype
        floats = pose.floats[:, self.float_source] * self.float_sign.astype(dtype)
        quats = pose.quats[:, self.quat_source] * self.reflect.astype(pose.quats.dtype)
        if self.quat_general.size:
            g = self.quat_general
            qd = pose.quats.dtype
            quats[:, g] = Q.multiply(Q.multiply(self.quat_pre.astype(qd), quats[:, g]), self.quat_post.astype(qd))
        for block in self.euler_blocks:
            q = Q.from_euler(pose.floats[:, block.src], block.src_order) * self.reflect.astype(dtype)
            q = Q.multiply(Q.multiply(block.pre.astype(dtype), q), block.post.astype(dtype))
            floats[:, block.dst] = Q.to_euler(q, block.dst_order)
        for block in self.translation_blocks:
            safe = np.where(block.src >= 0, block.src, 0)
            t = np.where(block.src >= 0, pose.floats[:, safe], block.src_default.astype(dtype))
            out = np.einsum("gij,bgj->bgi", block.matrix.astype(dtype), t)
            keep = block.dst >= 0
            floats[:, block.dst[keep]] = out[:, keep]
        return Pose(floats, quats)

    @classmethod
    def build(cls, rig: Rig) -> "MirrorTable":
        rig = _filled(rig)
        plane = rig.mirror_plane
        refl = reflect_signs(plane)
        float_source = np.array([f.mirror for f in rig.floats], dtype=np.intp)
        float_sign = np.array([f.mirror_sign for f in rig.floats], dtype=np.float64)
        quat_source = np.array([q.mirror for q in rig.quats], dtype=np.intp)
        empty_q = np.zeros((0, 4))
        if MirrorMode(rig.mirror_mode) is not MirrorMode.MODEL_SPACE or not rig.joints:
            return cls(float_source, float_sign, quat_source, refl, np.zeros(0, np.intp), empty_q, empty_q)
        pre, post = _model_space_constants(rig, refl)
        return cls(float_source, float_sign, quat_source, refl, *_general_slots(rig, pre, post),
                   euler_blocks=_euler_blocks(rig, pre, post),
                   translation_blocks=_translation_blocks(rig, pre, plane))


def _is_identity(q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    return np.abs(q[..., 0]) > 1.0 - tol


def _model_space_constants(rig: Rig, refl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A (J, 4), B (J, 4)) of the model-space mirror ``L'_i = A_i ⊗ reflect(L_p) ⊗ B_i``."""
    kin = layout(rig)
    local = kin.local_rotations(rig.rest_pose(1, dtype=np.float64))[0]
    world = local.copy()
    for joints, parents in kin.levels:
        world[joints] = Q.multiply(world[parents], local[joints])
    partner = np.asarray(rig.joint_mirror, dtype=np.intp)
    # C_i = reflect(G_partner)⁻¹ ⊗ G_i: the frame change from the mirrored partner to i at rest.
    c = Q.multiply(Q.conjugate(world[partner] * refl), world)
    post = c
    pre = Q.identity(len(rig.joints))
    parents = kin.parents
    for i, p in enumerate(partner):
        if p < i:
            continue  # set with its partner below
        pre[i] = Q.conjugate(c[parents[i]]) if parents[i] >= 0 else Q.identity()
        if p != i:
            # A_p = reflect(A_i)⁻¹ keeps mirror∘mirror the identity even when the hierarchy
            # is not quite symmetric (for a symmetric one it equals C_parent(p)⁻¹).
            pre[p] = Q.conjugate(pre[i] * refl)
    return Q.canonical(pre), Q.canonical(post)


def _general_slots(rig: Rig, pre: np.ndarray, post: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    slots, a, b = [], [], []
    for s, slot in enumerate(rig.quats):
        joint = slot.joint
        if joint < 0:
            joint = next((i for i, j in enumerate(rig.joints) if j.quat == s), -1)
        if joint < 0 or (_is_identity(pre[joint]) and _is_identity(post[joint])):
            continue
        slots.append(s)
        a.append(pre[joint])
        b.append(post[joint])
    return (np.array(slots, dtype=np.intp), np.array(a).reshape(-1, 4), np.array(b).reshape(-1, 4))


def _euler_blocks(rig: Rig, pre: np.ndarray, post: np.ndarray) -> tuple[EulerBlock, ...]:
    groups: dict[tuple[str, str], list[tuple[tuple[int, ...], tuple[int, ...], np.ndarray, np.ndarray]]] = {}
    partner = rig.joint_mirror
    for i, joint in enumerate(rig.joints):
        if joint.quat >= 0 or not joint.euler:
            continue
        src_joint = rig.joints[partner[i]]
        same_order = src_joint.euler_order.lower() == joint.euler_order.lower()
        trivial = _is_identity(pre[i]) and _is_identity(post[i])
        if (trivial and same_order) or not src_joint.euler:
            continue
        if len(joint.euler) != 3 or len(src_joint.euler) != 3:
            continue  # one- or two-axis joints keep the channel-by-channel rule
        key = (src_joint.euler_order.lower(), joint.euler_order.lower())
        groups.setdefault(key, []).append((src_joint.euler, joint.euler, pre[i], post[i]))
    return tuple(EulerBlock(s_order, d_order,
                            np.array([m[0] for m in members], dtype=np.intp),
                            np.array([m[1] for m in members], dtype=np.intp),
                            np.array([m[2] for m in members]), np.array([m[3] for m in members]))
                 for (s_order, d_order), members in groups.items())


def _translation_blocks(rig: Rig, pre: np.ndarray, plane: str) -> tuple[TranslationBlock, ...]:
    m = np.eye(3)
    m[_plane_axis(plane), _plane_axis(plane)] = -1.0
    src, dst, default, matrix = [], [], [], []
    partner = rig.joint_mirror
    for i, joint in enumerate(rig.joints):
        if all(t < 0 for t in joint.translation):
            continue
        if _is_identity(pre[i]):
            continue  # t' = M t: the channel signs already do it
        mat = Q.to_matrix(pre[i]) @ m
        p = rig.joints[partner[i]]
        src.append(p.translation)
        dst.append(joint.translation)
        default.append(p.offset)
        matrix.append(mat)
    if not src:
        return ()
    return (TranslationBlock(np.array(src, dtype=np.intp), np.array(dst, dtype=np.intp),
                             np.array(default, dtype=np.float64), np.array(matrix)),)


def mirror_table(rig: Rig) -> MirrorTable:
    """The rig's `MirrorTable`, built on first use and cached on the rig."""
    cached = rig.__dict__.get("_mirror_table")
    if cached is None:
        cached = MirrorTable.build(rig)
        object.__setattr__(rig, "_mirror_table", cached)
    return cached


def mirror_pose(rig: Rig, pose: Pose) -> Pose:
    """`pose` (a batch) mirrored left/right; a new Pose, the input is unchanged."""
    return mirror_table(rig).apply(pose)


# -- is the rest pose symmetric? ----------------------------------------------------------

def _reflection(plane: str) -> np.ndarray:
    m = np.eye(3)
    m[_plane_axis(plane), _plane_axis(plane)] = -1.0
    return m


def _rest_positions(rig: Rig) -> np.ndarray:
    """(J, 3) rest positions relative to the root (the mirror keeps the root on its side)."""
    world = rig.forward_kinematics(rig.rest_pose(1, dtype=np.float64))[0, :, :3, 3]
    return world - world[0]


def rest_asymmetry(rig: Rig) -> np.ndarray:
    """(J,) distance from each joint's rest position to its partner's, reflected.

    Zero on a rig that is symmetric at rest. Model-space mirroring maps rest onto rest,
    so the joints of a mirrored pose miss the reflected positions by about these
    distances (carried along by the pose); see docs/poses-rigs-clips.md, "The limit".
    """
    rig = _filled(rig)
    rest = _rest_positions(rig)
    partner = np.asarray(rig.joint_mirror, dtype=np.intp)
    return np.linalg.norm(rest - rest[partner] @ _reflection(rig.mirror_plane).T, axis=-1)


def check_rest_symmetry(rig: Rig, tolerance: float = 0.05) -> list[Diagnostic]:
    """A warning (code ``mirror-rest-asymmetric``) when some joint's `rest_asymmetry` is
    more than `tolerance` times the rest pose's size, else nothing.

    The message names the worst joint and the joint where its asymmetry starts (its
    highest ancestor still within tolerance, whose children are laid out asymmetrically).
    The usual causes, told apart in the hint: joints off the plane without a partner by
    name, or a subtree whose bind orientation lives in its rotation channels, so that the
    all-zero pose is not the rig's symmetric bind pose (docs/poses-rigs-clips.md, "The
    limit"). CMU captures stay under the default (their bones' own asymmetry, about 2 %).
    """
    rig = _filled(rig)
    if not rig.joints:
        return []
    rest = _rest_positions(rig)
    size = float(np.ptp(rest, axis=0).max())
    asym = rest_asymmetry(rig)
    limit = tolerance * size
    worst = int(np.argmax(asym))
    if size == 0.0 or asym[worst] <= limit:
        return []
    names = rig.joint_names
    start = worst
    while rig.joints[start].parent >= 0 and asym[rig.joints[start].parent] > limit:
        start = rig.joints[start].parent
    origin = rig.joints[start].parent
    below = f"below {names[origin]!r}" if origin >= 0 else f"at {names[start]!r}"
    over = np.flatnonzero(asym > limit)
    unpaired = [names[i] for i in over if rig.joint_mirror[i] == i]
    if rig.joint_mirror[worst] == worst:
        hint = (f"{len(unpaired)} of them have no partner by name ({', '.join(map(repr, unpaired[:4]))}"
                f"{', …' if len(unpaired) > 4 else ''}): pair them with "
                "with_mirror_tables(rig, overrides={...}), or check rig.mirror_plane")
    else:
        where = names[origin] if origin >= 0 else names[start]
        hint = (f"the rotation channels of {where!r} and below may hold the bind orientation, "
                "so that the all-zero pose is not the bind pose: set their rest values to the "
                "bind values (docs/poses-rigs-clips.md, 'The limit')")
    return [Diagnostic(
        "mirror-rest-asymmetric",
        f"rest pose is not mirror-symmetric across the {rig.mirror_plane} = 0 plane: "
        f"{names[worst]!r} is {asym[worst]:.3g} from its partner's reflected position "
        f"({100 * asym[worst] / size:.1f} % of the rig's {size:.3g}); {len(over)} joints over "
        f"{100 * tolerance:g} %, starting {below}; mirrored poses are off by about as much there",
        Severity.WARNING, file=rig.source or None, hint=hint)]
