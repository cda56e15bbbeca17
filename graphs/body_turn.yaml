# yaml-language-server: $schema=../schemas/graph.schema.json
# Body turn, the lecture's way: a turn delta is the turning walk minus the straight
# walk (subtract), scaled by how much we turn (scale), added back on the walk (add).
# turn = +1 leans fully into a left turn, -1 into a right turn, 0 walks straight.
# body_turn_add_scale.yaml computes the same pose with the precomputed add_scale node.
#   graphrt run graphs/body_turn.yaml --set turn=0.6 --duration 2
graphrt: 1
name: body_turn
description: Body turn with subtract, scale and add.
rig: rigs/humanoid.skel
clips:
  walk: {source: clips/walk.anim, velocity: 1.4}
  turn_left: {source: clips/turn_left.anim}
  turn_right: {source: clips/turn_right.anim}
parameters:
  turn: {type: float, default: 0.0, min: -1.0, max: 1.0, description: "+1 full left, -1 full right"}
nodes:
  walk_p: {type: clip, clip: walk}
  left_p: {type: clip, clip: turn_left}        # same length and phase as the walk
  right_p: {type: clip, clip: turn_right}
  left_delta: {type: subtract, a: left_p, b: walk_p}
  right_delta: {type: subtract, a: right_p, b: walk_p}
  left_scaled: {type: scale, input: left_delta, f: "max(turn, 0)"}
  right_scaled: {type: scale, input: right_delta, f: "max(-turn, 0)"}
  with_left: {type: add, a: walk_p, b: left_scaled}
  turned: {type: add, a: with_left, b: right_scaled}
output: turned
