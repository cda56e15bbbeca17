# yaml-language-server: $schema=../schemas/graph.schema.json
# Aiming with a bilinear blend of four poses: the corners of the aim grid at
# yaw +-45 deg and pitch +-45 deg. s runs right (0) to left (1), t down (0) to up (1).
#   graphrt run graphs/aim_bilinear.yaml --set aim_yaw=20 --set aim_pitch=-10
graphrt: 1
name: aim_bilinear
description: Aim by bilinear blending of four corner poses.
rig: rigs/humanoid.skel
clips:
  aim_r45_d45: {source: clips/aim_r45_d45.anim}
  aim_l45_d45: {source: clips/aim_l45_d45.anim}
  aim_r45_u45: {source: clips/aim_r45_u45.anim}
  aim_l45_u45: {source: clips/aim_l45_u45.anim}
parameters:
  aim_yaw: {type: float, default: 0.0, min: -45.0, max: 45.0, description: "degrees, + is left"}
  aim_pitch: {type: float, default: 0.0, min: -45.0, max: 45.0, description: "degrees, + is up"}
nodes:
  right_down: {type: pose, clip: aim_r45_d45, time: 0.0}
  left_down: {type: pose, clip: aim_l45_d45, time: 0.0}
  right_up: {type: pose, clip: aim_r45_u45, time: 0.0}
  left_up: {type: pose, clip: aim_l45_u45, time: 0.0}
  aim:
    type: bilinear
    inputs: [right_down, left_down, right_up, left_up]
    s: "clamp((aim_yaw + 45) / 90, 0, 1)"
    t: "clamp((aim_pitch + 45) / 90, 0, 1)"
output: aim
