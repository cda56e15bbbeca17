# yaml-language-server: $schema=../schemas/graph.schema.json
# Body turn with add_scale: base + f * delta in one node (the lecture's precomputed
# blender). Same clips, same deltas and the same pose as body_turn.yaml.
#   graphrt run graphs/body_turn_add_scale.yaml --set turn=-0.4 --duration 2
graphrt: 1
name: body_turn_add_scale
description: Body turn with add_scale (same pose as body_turn.yaml).
rig: rigs/humanoid.skel
clips:
  walk: {source: clips/walk.anim, velocity: 1.4}
  turn_left: {source: clips/turn_left.anim}
  turn_right: {source: clips/turn_right.anim}
parameters:
  turn: {type: float, default: 0.0, min: -1.0, max: 1.0, description: "+1 full left, -1 full right"}
nodes:
  walk_p: {type: clip, clip: walk}
  left_p: {type: clip, clip: turn_left}
  right_p: {type: clip, clip: turn_right}
  left_delta: {type: subtract, a: left_p, b: walk_p}
  right_delta: {type: subtract, a: right_p, b: walk_p}
  with_left: {type: add_scale, base: walk_p, delta: left_delta, f: "max(turn, 0)"}
  turned: {type: add_scale, base: with_left, delta: right_delta, f: "max(-turn, 0)"}
output: turned
