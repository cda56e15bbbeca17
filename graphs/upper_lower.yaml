# yaml-language-server: $schema=../schemas/graph.schema.json
# Upper/lower body combine: the legs and pelvis walk, the upper body (the spine and
# everything below it in the hierarchy: chest, neck, head, arms) aims. The mask is a
# list of joint globs; "spine/**" is the spine joint and all its descendants.
# aim_weight fades the aiming upper body in over the walking one.
#   graphrt run graphs/upper_lower.yaml --set aim_yaw=30 --duration 2
graphrt: 1
name: upper_lower
description: Walk below, aim above, assembled by channel masks.
rig: rigs/humanoid.skel
clips:
  walk: {source: clips/walk.anim, velocity: 1.4}
  aim_r45_d45: {source: clips/aim_r45_d45.anim}
  aim_l45_d45: {source: clips/aim_l45_d45.anim}
  aim_r45_u45: {source: clips/aim_r45_u45.anim}
  aim_l45_u45: {source: clips/aim_l45_u45.anim}
masks:
  upper: ["spine/**"]
parameters:
  aim_yaw: {type: float, default: 0.0, min: -45.0, max: 45.0, description: "degrees, + is left"}
  aim_pitch: {type: float, default: 0.0, min: -45.0, max: 45.0, description: "degrees, + is up"}
  aim_weight: {type: float, default: 1.0, min: 0.0, max: 1.0, description: "0 walk arms, 1 aim"}
nodes:
  walk_p: {type: clip, clip: walk}
  right_down: {type: pose, clip: aim_r45_d45, time: 0.0}
  left_down: {type: pose, clip: aim_l45_d45, time: 0.0}
  right_up: {type: pose, clip: aim_r45_u45, time: 0.0}
  left_up: {type: pose, clip: aim_l45_u45, time: 0.0}
  aim:
    type: bilinear
    inputs: [right_down, left_down, right_up, left_up]
    s: "clamp((aim_yaw + 45) / 90, 0, 1)"
    t: "clamp((aim_pitch + 45) / 90, 0, 1)"
  body:
    type: combine
    base: walk_p
    parts:
      - {input: aim, mask: upper, weight: aim_weight}
output: body
