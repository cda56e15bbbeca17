"""Pydantic models of the graph document format, version 1 (see docs/format.md).

These models are the *raw, editable* form of a graph file: names are plain strings
(node inputs, clip names, states), expressions are kept as written (number, bool or
string, parsed later by `graphrt.document.expr`). Resolving names, checking types and
building the typed DAG is the validator's job (`graphrt.compile`); nothing here reads
files or knows about the rig.

Every model forbids unknown keys, validates strictly (no "1.5" → 1.5 coercion: YAML
and JSON already give typed values) and describes every field: the descriptions become
the JSON Schema's (`graphrt schema`), which editors show as hover text.

Unions that pick a model by its content (nodes by `type`, the rig by its shape, walls
by their key) use callable discriminators whose tags carry a ``=`` (``"node=clip"``),
so a tag can never be mistaken for a document key when the reader turns pydantic's
error locations back into document paths.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import (BaseModel, ConfigDict, Discriminator, Field, PlainValidator, Tag,
                      WithJsonSchema, model_validator)
from pydantic_core import PydanticCustomError

FORMAT_VERSION = 1
"""The document format version this package reads (the value of the `graphrt:` key)."""


# -- shared field types ------------------------------------------------------------------

def _check_expression(value: Any) -> bool | int | float | str:
    """An expression as written: a number, true/false, or a string in the expression language."""
    if isinstance(value, (bool, int, float, str)):
        return value
    raise PydanticCustomError(
        "expression_type", "expected a number, true/false or an expression string, got {got}",
        {"got": type(value).__name__})


Expression = Annotated[
    Union[bool, int, float, str],
    PlainValidator(_check_expression),
    WithJsonSchema({"anyOf": [{"type": "number"}, {"type": "boolean"}, {"type": "string"}]}),
]
"""A number, a boolean or a string in the expression language (docs/expressions.md)."""

Name = Annotated[str, Field(min_length=1)]
Identifier = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]

NODE_TYPES: tuple[str, ...] = (
    "clip", "pose", "dissolve", "add", "subtract", "scale", "add_scale", "bilinear",
    "trilinear", "blendspace", "combine", "mirror", "clamp", "graph", "state_machine",
)
"""Every node type of format version 1, in the design's order."""

END_BEHAVIOURS = ("loop", "hold", "stop", "event")
EndBehaviour = Literal["loop", "hold", "stop", "event"]


class Spec(BaseModel):
    """Base of every document model: unknown keys are errors, values are not coerced."""

    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=True,
                              validate_default=False)


def _exclusive(spec: BaseModel, keys: tuple[str, ...], *, required: bool) -> None:
    """Raise a `keys` error unless at most one (exactly one when `required`) of `keys` is set."""
    given = [k for k in keys if getattr(spec, k) is not None]
    if len(given) > 1 or (required and not given):
        names = ", ".join(f"`{k}`" for k in keys)
        raise PydanticCustomError(
            "exclusive_keys",
            ("give one of {names}, not {given}" if given else "give one of {names}"),
            {"names": names, "given": " and ".join(f"`{k}`" for k in given), "keys": keys})


def _field(description: str, default: Any = ..., **kwargs: Any) -> Any:
    return Field(default, description=description, **kwargs)


# -- rig -------------------------------------------------------------------------------

ChannelName = Literal["tx", "ty", "tz", "rx", "ry", "rz", "sx", "sy", "sz", "quat"]


class JointSpec(Spec):
    """One joint of an inline rig. Its pose channels are named ``JOINT.tx`` … ``JOINT.sz``
    (floats) and ``JOINT`` (a quaternion slot, channel `quat`)."""

    parent: Name | None = _field(
        "Name of the parent joint (declared earlier in `joints`); omitted for the root.", None)
    offset: Vec3 = _field(
        "Rest translation from the parent joint, metres [x, y, z]; translation channels "
        "replace it when present.", [0.0, 0.0, 0.0])
    channels: list[ChannelName] = _field(
        "The joint's animated degrees of freedom: tx ty tz (translation), rx ry rz (Euler "
        "angles, radians), sx sy sz (scale) and/or quat (one quaternion slot).", [])
    euler_order: Annotated[str, Field(pattern=r"^[xyz]{3}$")] = _field(
        "Euler factors of the rotation matrix product, left to right: 'zyx' is "
        "Rz·Ry·Rx (x applied first, the CSE169 convention).", "zyx")
    rest: dict[str, float] = _field(
        "Rest values per channel of this joint, e.g. {rz: 0.3}; others rest at the "
        "offset, 0 rad and scale 1.", {})
    rest_rotation: Annotated[list[float], Field(min_length=4, max_length=4)] | None = _field(
        "Rest rotation as a unit quaternion [w, x, y, z] (rest value of the quat channel, "
        "and the rotation used when the joint has no rotation channels).", None)
    limits: dict[str, Annotated[list[float | None], Field(min_length=2, max_length=2)]] = _field(
        "DOF limits per channel as [min, max] (null: unlimited side), applied by `clamp` "
        "nodes, e.g. {rx: [-0.5, 1.2]}.", {})


class FloatSpec(Spec):
    """An extra float channel of an inline rig that no joint drives (e.g. a blend-shape
    weight), or an override of a joint channel's properties."""

    kind: Literal["translation", "angle", "scale", "scalar"] = _field(
        "How the float blends: translation (metres), angle (radians, lerp the short way), "
        "scale (multiplicative), scalar.", "scalar")
    axis: Literal["x", "y", "z"] | None = _field(
        "Axis of a translation, angle or scale float.", None)
    joint: Name | None = _field("Joint this float drives, if any.", None)
    rest: float = _field("Rest (default) value.", 0.0)
    min: float | None = _field("Lower limit applied by `clamp` nodes.", None)
    max: float | None = _field("Upper limit applied by `clamp` nodes.", None)
    mirror: Name | None = _field(
        "Mirror partner channel (swapped by `mirror` nodes); omitted: itself.", None)
    mirror_sign: Literal[-1, 1] | None = _field(
        "Sign applied when mirroring (+1 or -1); omitted: the rig's mirror rule.", None)


class MirrorSpec(Spec):
    """How `mirror` nodes swap left and right: partners by name pattern, plus overrides."""

    mode: Literal["symmetric_frames", "model_space"] | None = _field(
        "symmetric_frames: joint frames are mirror-symmetric (CSE169 rigs); model_space: "
        "mirror rotations in model space (BVH, glTF). Omitted: the loader's choice.", None)
    plane: Literal["x", "y", "z"] = _field("Axis normal to the mirror plane.", "x")
    patterns: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = _field(
        "Name pairs that mark left/right partners, tried in order, e.g. "
        "[[_l, _r], [Left, Right]].", [["_l", "_r"], ["_L", "_R"], ["Left", "Right"],
                                         ["left", "right"], ["l_", "r_"], ["L_", "R_"]])
    pairs: dict[str, str] = _field(
        "Explicit joint (or channel) partners that override the patterns, e.g. "
        "{lhumerus: rhumerus}.", {})
    signs: dict[str, Literal[-1, 1]] = _field(
        "Explicit mirror signs per float channel, e.g. {root.rz: -1}.", {})


class RigFileSpec(Spec):
    """A rig read from a file, with loader options."""

    source: Name = _field(
        "Path of a .skel, .bvh, .gltf or .glb file, relative to the document.")
    scale: float | None = _field(
        "Unit conversion factor applied to translations (e.g. 0.056444 for CMU BVH "
        "inches→metres).", None)
    quaternions: bool | None = _field(
        "BVH only: one quaternion slot per joint instead of Euler angle floats.", None)
    masks: dict[str, list[str]] = _field(
        "Named channel masks, name -> list of globs over channel or joint names.", {})
    mirror: MirrorSpec | None = _field("Mirror rules overriding the loader's.", None)


class RigSpec(Spec):
    """An inline rig: the joint hierarchy and channels written in the document."""

    name: str | None = _field("Rig name; omitted: the document's name.", None)
    joints: dict[str, JointSpec] = _field(
        "Joints by name, parents before children; the first is the root.", min_length=1)
    floats: dict[str, FloatSpec] = _field(
        "Extra float channels (or overrides of joint channels) by channel name.", {})
    masks: dict[str, list[str]] = _field(
        "Named channel masks, name -> list of globs over channel or joint names, e.g. "
        "{upper: ['spine*', 'arm_*']}.", {})
    mirror: MirrorSpec | None = _field("How mirror nodes pair and flip channels.", None)


def _rig_tag(value: Any) -> str:
    if isinstance(value, str):
        return "rig=path"
    if isinstance(value, dict) and "source" in value:
        return "rig=file"
    if isinstance(value, RigFileSpec):
        return "rig=file"
    return "rig=inline"


RigRef = Annotated[
    Union[
        Annotated[str, Tag("rig=path")],
        Annotated[RigFileSpec, Tag("rig=file")],
        Annotated[RigSpec, Tag("rig=inline")],
    ],
    Discriminator(_rig_tag),
]


# -- clips, parameters -------------------------------------------------------------------

class SyncSpec(Spec):
    """Sync settings of a clip: where its cycle starts, for phase-matched blends."""

    offset: float = _field(
        "Sync offset o in seconds: the clip time that matches phase 0 of the sync group "
        "(e.g. the left foot down).", 0.0)


class ClipSpec(Spec):
    """An animation clip used by the document, read from a file and optionally cut."""

    source: Name = _field(
        "Path of a .anim, .bvh, .gltf or .glb file, relative to the document.")
    animation: Annotated[str, Field(min_length=1)] | Annotated[int, Field(ge=0)] | None = _field(
        "glTF: which animation, by name or index; omitted: the first.", None)
    range: Annotated[list[float], Field(min_length=2, max_length=2)] | None = _field(
        "Cut: play source times [a, b] (seconds); the cut cycles as a whole.", None)
    scale: float | None = _field(
        "Unit conversion factor applied to translations (e.g. CMU BVH inches→metres).", None)
    quaternions: bool | None = _field(
        "BVH only: read rotations as quaternion slots instead of Euler angle floats.", None)
    sync: SyncSpec | None = _field("Sync settings for phase-matched blends.", None)
    velocity: float | None = _field(
        "Forward speed the clip animates, m/s; becomes the constant float channel "
        "mover.velocity, blended like a scalar.", None)
    markers: dict[Name, list[float]] = _field(
        "Named marker times (seconds): each sends an event of that name as a player "
        "passes it, e.g. {left_foot_down: [0.12]}.", {})
    events: dict[Name, list[float]] = _field(
        "Named clip event times (seconds), sent like markers.", {})
    root_motion: Literal["extract", "none"] = _field(
        "extract: move the root's horizontal travel and yaw into mover.* channels, leaving "
        "the clip in place; none: keep the clip as authored.", "none")


class ParameterSpec(Spec):
    """A named input set by the host every frame (`crowd.set(name, values)`)."""

    type: Literal["float", "int", "bool"] = _field("Value type: float, int or bool.", "float")
    default: bool | int | float | None = _field(
        "Initial value; omitted: 0, or false for bool.", None)
    min: float | None = _field("Lowest allowed value (numbers only).", None)
    max: float | None = _field("Highest allowed value (numbers only).", None)
    description: str | None = _field("What the parameter means, for people.", None)

    @model_validator(mode="after")
    def _range_only_for_numbers(self) -> "ParameterSpec":
        # A range on a bool would be silently ignored; say so where it is written.
        given = tuple(k for k in ("min", "max") if getattr(self, k) is not None)
        if self.type == "bool" and given:
            raise PydanticCustomError(
                "exclusive_keys", "{given}: a range is for float and int parameters, not `type: bool`,",
                {"given": " and ".join(f"`{k}`" for k in given), "keys": ("type",) + given})
        return self


# -- nodes -------------------------------------------------------------------------------

class NodeSpec(Spec):
    """Base of node models: `type` selects the model."""


class ClipNode(NodeSpec):
    """A player: plays a clip with its own time, rate and end behaviour."""

    type: Literal["clip"] = _field("Node type.")
    clip: Name = _field("Name of a clip under `clips:`.")
    rate: Expression = _field("Playback rate (negative plays backwards).", 1.0)
    paused: Expression = _field("Boolean: when true the player's time stands still.", False)
    start: float = _field("Clip time at which the player starts, seconds.", 0.0)
    end: EndBehaviour = _field(
        "At the clip's end: loop, hold (the last frame), stop (weight 0) or event "
        "(send `event`, then hold).", "loop")
    event: Name = _field("Event sent at the end when end is 'event'.", "END")
    sync: Name | None = _field(
        "Sync group name: players of one group stay in phase.", None)


class PoseNode(NodeSpec):
    """A constant pose: the rest pose, a clip sampled at a time, or channel values."""

    type: Literal["pose"] = _field("Node type.")
    rest: bool | None = _field("true: the rig's rest pose.", None)
    clip: Name | None = _field("Name of a clip to sample at `time`.", None)
    time: Expression | None = _field("Clip time in seconds (with `clip`).", None)
    values: dict[str, Expression] | None = _field(
        "Channel values over the rest pose, e.g. {head.rx: 0.3}.", None)

    @model_validator(mode="after")
    def _one_source(self) -> "PoseNode":
        _exclusive(self, ("rest", "clip", "values"), required=True)
        if self.time is not None and self.clip is None:
            raise PydanticCustomError("exclusive_keys", "`time` goes with `clip`", {"keys": ("time",)})
        return self


class DissolveNode(NodeSpec):
    """Cross dissolve: lerp(t, a, b) of floats (angles the short way), slerp of quaternions."""

    type: Literal["dissolve"] = _field("Node type.")
    a: Name = _field("Input node at t = 0.")
    b: Name = _field("Input node at t = 1.")
    t: Expression = _field("Blend factor in [0, 1].")
    sync: bool = _field("Keep the two inputs' players in phase (walk ↔ run).", False)


class AddNode(NodeSpec):
    """a + b: floats add, quaternions compose qa ⊗ qb."""

    type: Literal["add"] = _field("Node type.")
    a: Name = _field("Base pose node.")
    b: Name = _field("Pose node added on top.")


class SubtractNode(NodeSpec):
    """a − b: floats subtract, quaternions qb⁻¹ ⊗ qa (so add(b, subtract(a, b)) == a)."""

    type: Literal["subtract"] = _field("Node type.")
    a: Name = _field("Pose node subtracted from.")
    b: Name = _field("Pose node subtracted.")


class ScaleNode(NodeSpec):
    """f · input: floats multiply, quaternions slerp(identity, q, f)."""

    type: Literal["scale"] = _field("Node type.")
    input: Name = _field("Input pose node.")
    f: Expression = _field("Scale factor.")


class AddScaleNode(NodeSpec):
    """base + f · delta (the precomputed body-turn blender)."""

    type: Literal["add_scale"] = _field("Node type.")
    base: Name = _field("Base pose node.")
    delta: Name = _field("Delta pose node (usually a subtract).")
    f: Expression = _field("Factor applied to the delta.")


class BilinearNode(NodeSpec):
    """Bilinear blend of four corner poses."""

    type: Literal["bilinear"] = _field("Node type.")
    inputs: Annotated[list[Name], Field(min_length=4, max_length=4)] = _field(
        "Corner nodes [p00, p10, p01, p11] at (s, t) = (0,0) (1,0) (0,1) (1,1).")
    s: Expression = _field("First blend coordinate in [0, 1].")
    t: Expression = _field("Second blend coordinate in [0, 1].")


class TrilinearNode(NodeSpec):
    """Trilinear blend of eight corner poses."""

    type: Literal["trilinear"] = _field("Node type.")
    inputs: Annotated[list[Name], Field(min_length=8, max_length=8)] = _field(
        "Corner nodes in binary order of (s, t, u): 000, 100, 010, 110, 001, 101, 011, 111.")
    s: Expression = _field("First blend coordinate in [0, 1].")
    t: Expression = _field("Second blend coordinate in [0, 1].")
    u: Expression = _field("Third blend coordinate in [0, 1].")


class BlendSample(Spec):
    """One sample of a blend space: a pose node placed at a point."""

    at: Annotated[list[float], Field(min_length=1, max_length=3)] = _field(
        "Position of the sample: [x], [x, y] or [x, y, z] (one value per blend axis).")
    input: Name = _field("Pose node at this point.")


class BlendspaceNode(NodeSpec):
    """1D/2D/3D blend space: a grid blends the corners around the point, scattered samples
    blend by triangulation."""

    type: Literal["blendspace"] = _field("Node type.")
    samples: Annotated[list[BlendSample], Field(min_length=1)] = _field(
        "The samples; every `at` has as many values as there are axes (x, y, z).")
    x: Expression = _field("Blend coordinate along the first axis.")
    y: Expression | None = _field("Blend coordinate along the second axis (2D, 3D).", None)
    z: Expression | None = _field("Blend coordinate along the third axis (3D).", None)
    sync: bool = _field("Keep the samples' players in phase.", False)


class CombinePart(Spec):
    """One part of a combine node: the channels of a mask taken from an input."""

    input: Name = _field("Pose node the part's channels come from.")
    mask: Name | Annotated[list[str], Field(min_length=1)] = _field(
        "A mask name (rig or document `masks:`) or a list of globs over channel/joint names.")
    weight: Expression = _field("Blend weight of this part over what is below it, [0, 1].", 1.0)


class CombineNode(NodeSpec):
    """Assemble a pose from parts by channel masks, applied in order over `base`."""

    type: Literal["combine"] = _field("Node type.")
    base: Name | None = _field("Pose node under the parts; omitted: the rest pose.", None)
    parts: Annotated[list[CombinePart], Field(min_length=1)] = _field(
        "Parts applied in order, each over the result of the previous ones.")


class MirrorNode(NodeSpec):
    """Swap left/right partners and flip signs per the rig's mirror table."""

    type: Literal["mirror"] = _field("Node type.")
    input: Name = _field("Input pose node.")


class ClampNode(NodeSpec):
    """Apply the rig's DOF limits (min/max) to the input."""

    type: Literal["clamp"] = _field("Node type.")
    input: Name = _field("Input pose node.")


class GraphNode(NodeSpec):
    """Use a named subgraph (under `graphs:`) as one node."""

    type: Literal["graph"] = _field("Node type.")
    graph: Name = _field("Name of a subgraph under `graphs:`.")


class StateMachineNode(NodeSpec):
    """Run a state machine (under `machines:`); outputs the current state's pose."""

    type: Literal["state_machine"] = _field("Node type.")
    machine: Name = _field("Name of a machine under `machines:`.")


NODE_MODELS: dict[str, type[NodeSpec]] = {
    "clip": ClipNode, "pose": PoseNode, "dissolve": DissolveNode, "add": AddNode,
    "subtract": SubtractNode, "scale": ScaleNode, "add_scale": AddScaleNode,
    "bilinear": BilinearNode, "trilinear": TrilinearNode, "blendspace": BlendspaceNode,
    "combine": CombineNode, "mirror": MirrorNode, "clamp": ClampNode, "graph": GraphNode,
    "state_machine": StateMachineNode,
}
"""Node type name -> model class."""

NODE_TAG_PREFIX = "node="


def _node_tag(value: Any) -> str | None:
    kind = value.get("type") if isinstance(value, dict) else getattr(value, "type", None)
    if kind is None:
        return None
    return f"{NODE_TAG_PREFIX}{kind}"


Node = Annotated[
    Union[tuple(Annotated[model, Tag(f"{NODE_TAG_PREFIX}{name}")]
                for name, model in NODE_MODELS.items())],  # type: ignore[misc]
    Discriminator(_node_tag),
]
"""Any node; `type` selects the model."""

NodeMap = dict[Name, Node]


class SubgraphSpec(Spec):
    """A named subgraph: same shape as the top level; sees the document's clips,
    parameters and events."""

    nodes: NodeMap = _field("The subgraph's nodes, name -> node.", min_length=1)
    output: Name = _field("The node whose pose the subgraph outputs.")
    description: str | None = _field("What the subgraph does, for people.", None)


# -- machines ----------------------------------------------------------------------------

class ActionSpec(Spec):
    """Logic run when a state is entered or left."""

    set: dict[str, Expression] = _field(
        "Parameters to set, name -> value (an expression, evaluated at that moment).", {})
    send: list[Name] = _field("Events to send, in order.", [])
    launch: Expression | None = _field(
        "Set the mover's upward velocity, m/s (a jump).", None)


class StateSpec(Spec):
    """A state: plays a clip, a subgraph or a nested machine (none of them: the rest pose)."""

    clip: Name | None = _field("Name of a clip to play in this state.", None)
    end: EndBehaviour = _field(
        "With `clip`: loop, hold, stop, or event (send `event` at the end).", "loop")
    event: Name = _field("With `clip` and end: event — the event sent at the end.", "END")
    rate: Expression = _field("With `clip`: playback rate (negative plays backwards).", 1.0)
    start: float = _field("With `clip`: clip time at which the state starts, seconds.", 0.0)
    sync: Name | None = _field("With `clip`: sync group of the state's player.", None)
    graph: Name | None = _field("Name of a subgraph under `graphs:` that this state plays.", None)
    machine: Name | None = _field("Name of a nested machine under `machines:`.", None)
    history: bool = _field(
        "With `machine`: re-enter the nested machine's last active state (shallow history).",
        False)
    final: bool = _field(
        "A final state needs no way out; reaching it makes a parent state send END.", False)
    on_enter: ActionSpec | None = _field("Actions run when the state is entered.", None)
    on_exit: ActionSpec | None = _field("Actions run when the state is left.", None)
    description: str | None = _field("What the state is, for people.", None)

    @model_validator(mode="after")
    def _one_content(self) -> "StateSpec":
        _exclusive(self, ("clip", "graph", "machine"), required=False)
        return self


class TransitionSpec(Spec):
    """A transition: fires on an event and/or when a condition holds."""

    from_: Name = Field(..., alias="from", description='Source state, or "*" for any state '
                        '(a global transition).')
    to: Name = _field("Target state.")
    on: Name | None = _field(
        "Event that fires the transition (external, END, a marker or clip event name).", None)
    when: Expression | None = _field(
        "Boolean condition over parameters, time_in_state and phase; with `on`, checked "
        "when the event arrives.", None)
    fade: float | None = _field(
        "Cross-fade duration, seconds; omitted: the machine's `fade`.", None, ge=0.0)
    curve: Literal["linear", "smoothstep"] = _field("Shape of the fade weight.", "linear")
    sync: bool = _field("Start the target's player in phase with the source's.", False)

    @model_validator(mode="after")
    def _has_trigger(self) -> "TransitionSpec":
        if self.on is None and self.when is None:
            raise PydanticCustomError("exclusive_keys", "a transition needs `on` (an event) "
                                      "and/or `when` (a condition)", {"keys": ("on", "when")})
        return self


class MachineSpec(Spec):
    """A state machine: states, transitions and the initial state."""

    initial: Name = _field("The state entered first.")
    states: dict[Name, StateSpec] = _field("The states, name -> state.", min_length=1)
    transitions: list[TransitionSpec] = _field(
        "Transitions, in priority order (local before global, then document order).", [])
    fade: float = _field("Default fade of this machine's transitions, seconds.", 0.0, ge=0.0)
    description: str | None = _field("What the machine does, for people.", None)


# -- mover -------------------------------------------------------------------------------

class GroundSpec(Spec):
    """The ground the mover stands on."""

    height: float = _field("Height of the ground plane (y), metres.", 0.0)


class PlaneSpec(Spec):
    """An infinite wall: the points p with normal · p = offset."""

    normal: Vec3 = _field("Normal of the wall, pointing to the side the character stays on.")
    offset: float = _field("Signed distance of the plane from the origin along the normal.", 0.0)


class BoxSpec(Spec):
    """An axis-aligned box obstacle."""

    min: Vec3 = _field("Lowest corner [x, y, z], metres.")
    max: Vec3 = _field("Highest corner [x, y, z], metres.")


class PlaneWall(Spec):
    """A plane wall."""

    plane: PlaneSpec = _field("The wall's plane.")


class BoxWall(Spec):
    """A box obstacle."""

    box: BoxSpec = _field("The box.")


def _wall_tag(value: Any) -> str | None:
    if isinstance(value, dict):
        return "wall=box" if "box" in value and "plane" not in value else "wall=plane"
    return "wall=box" if isinstance(value, BoxWall) else "wall=plane"


Wall = Annotated[
    Union[Annotated[PlaneWall, Tag("wall=plane")], Annotated[BoxWall, Tag("wall=box")]],
    Discriminator(_wall_tag),
]


class MoverSpec(Spec):
    """The character mover: places each instance's root in the world (docs/mover.md)."""

    speed: Expression | None = _field(
        "Forward speed, m/s; omitted: the blended clip velocity of the output pose.", None)
    turn_rate: Expression | None = _field(
        "Turn rate about +y, rad/s (positive turns left: +z towards +x).", None)
    acceleration: float | None = _field("Speed-up limit, m/s²; null: unlimited.", None, ge=0.0)
    deceleration: float | None = _field("Slow-down limit, m/s²; null: unlimited.", None, ge=0.0)
    max_turn_rate: float | None = _field("Turn rate limit, rad/s; null: unlimited.", None, ge=0.0)
    root_motion: bool = _field(
        "Also move by the blended mover.* channels of the output pose (displacement).", False)
    gravity: float = _field("Downward acceleration, m/s².", 9.81)
    ground: GroundSpec = _field("The ground plane.", GroundSpec())
    near_ground: float = _field(
        "NEAR_GROUND is sent once when the height above the ground falls below this while "
        "descending, metres.", 0.3, ge=0.0)
    radius: float = _field("Collision radius against walls, metres.", 0.3, ge=0.0)
    walls: list[Wall] = _field("Walls and box obstacles; contact sends HIT_WALL once.", [])


# -- the document ------------------------------------------------------------------------

class GraphDocument(Spec):
    """A graphrt graph document (format version 1): a blend graph, its state machines and
    the rig, clips and parameters they use."""

    schema_: str | None = Field(None, alias="$schema", description=(
        "JSON files only: the JSON Schema the file follows, for editors "
        "(e.g. ../schemas/graph.schema.json)."))
    graphrt: Literal[1] = _field("Format version; this graphrt reads version 1.")
    name: Name | None = _field("Name of the graph; omitted: the file name without suffix.", None)
    description: str | None = _field("What the graph is for, for people.", None)
    rig: RigRef | None = _field(
        "The pose layout: a .skel / .bvh / .gltf path relative to this file, a mapping "
        "{source, scale, …}, or an inline rig {joints, floats, masks, mirror}.", None)
    clips: dict[Name, ClipSpec] = _field("Clips by name.", {})
    parameters: dict[Identifier, ParameterSpec] = _field(
        "Parameters by name (identifiers, usable in expressions).", {})
    events: list[Name] = _field(
        "Events the host may send. Built in, not listed: END, NEAR_GROUND, HIT_WALL and the "
        "clips' marker and event names.", [])
    masks: dict[Name, list[str]] = _field(
        "Named channel masks for combine nodes, name -> globs over channel or joint names.", {})
    nodes: NodeMap = _field("The top-level graph: node name -> node.", min_length=1)
    output: Name = _field("The node whose pose the graph outputs.")
    graphs: dict[Name, SubgraphSpec] = _field("Named subgraphs used by graph nodes and states.", {})
    machines: dict[Name, MachineSpec] = _field(
        "Named state machines used by state_machine nodes and states.", {})
    mover: MoverSpec | None = _field("The character mover; omitted: the root stays put.", None)


__all__ = [
    "FORMAT_VERSION", "NODE_TYPES", "NODE_MODELS", "END_BEHAVIOURS", "Expression", "Spec",
    "JointSpec", "FloatSpec", "MirrorSpec", "RigFileSpec", "RigSpec", "SyncSpec", "ClipSpec",
    "ParameterSpec", "NodeSpec", "ClipNode", "PoseNode", "DissolveNode", "AddNode",
    "SubtractNode", "ScaleNode", "AddScaleNode", "BilinearNode", "TrilinearNode",
    "BlendSample", "BlendspaceNode", "CombinePart", "CombineNode", "MirrorNode", "ClampNode",
    "GraphNode", "StateMachineNode", "Node", "SubgraphSpec", "ActionSpec", "StateSpec",
    "TransitionSpec", "MachineSpec", "GroundSpec", "PlaneSpec", "BoxSpec", "PlaneWall",
    "BoxWall", "MoverSpec", "GraphDocument",
]
