# yaml-language-server: $schema=../schemas/graph.schema.json
# Clamp after additive layers: two deltas added on the walk (a crouch, up to twice
# its depth, and the left-turn lean) can push joints past their limits — at depth 2
# the knees bend further than the rig allows (knee rx max 2.5 rad). The clamp node
# applies the rig's rotation limits (.skel rotxlimit/rotylimit/rotzlimit) last.
#   graphrt run graphs/clamp.yaml --set depth=2 --set lean=1 --duration 2
graphrt: 1
name: clamp
description: Additive layers on a walk, then the rig's joint limits.
rig: rigs/humanoid.skel
clips:
  walk: {source: clips/walk.anim, velocity: 1.4}
  stand: {source: clips/stand.anim}
  crouch: {source: clips/crouch.anim}
  turn_left: {source: clips/turn_left.anim}
parameters:
  depth: {type: float, default: 1.0, min: 0.0, max: 2.0, description: "how much of the crouch to add"}
  lean: {type: float, default: 0.0, min: 0.0, max: 1.5, description: "how much of the turn lean to add"}
nodes:
  walk_p: {type: clip, clip: walk}
  stand_pose: {type: pose, clip: stand, time: 0.0}
  crouch_pose: {type: pose, clip: crouch, time: 0.0}
  turn_p: {type: clip, clip: turn_left}
  crouch_delta: {type: subtract, a: crouch_pose, b: stand_pose}
  lean_delta: {type: subtract, a: turn_p, b: walk_p}
  crouched: {type: add_scale, base: walk_p, delta: crouch_delta, f: depth}
  layered: {type: add_scale, base: crouched, delta: lean_delta, f: lean}
  limited: {type: clamp, input: layered}
output: limited
