# yaml-language-server: $schema=../schemas/graph.schema.json
# Aiming with a 2D grid blend space: 21 poses on a grid of yaw -135..135 deg by
# pitch -45..45 deg in 45 deg steps. The four samples around (aim_yaw, aim_pitch) blend
# bilinearly; outside the grid the point clamps to its edge. At a grid point the
# output is that pose exactly.
#   graphrt run graphs/aim_blendspace.yaml --set aim_yaw=110 --set aim_pitch=30
graphrt: 1
name: aim_blendspace
description: Aim over a 7 x 3 grid blend space (yaw x pitch, degrees).
rig: rigs/humanoid.skel
clips:
  aim_r135_d45: {source: clips/aim_r135_d45.anim}
  aim_r90_d45: {source: clips/aim_r90_d45.anim}
  aim_r45_d45: {source: clips/aim_r45_d45.anim}
  aim_0_d45: {source: clips/aim_0_d45.anim}
  aim_l45_d45: {source: clips/aim_l45_d45.anim}
  aim_l90_d45: {source: clips/aim_l90_d45.anim}
  aim_l135_d45: {source: clips/aim_l135_d45.anim}
  aim_r135_0: {source: clips/aim_r135_0.anim}
  aim_r90_0: {source: clips/aim_r90_0.anim}
  aim_r45_0: {source: clips/aim_r45_0.anim}
  aim_0_0: {source: clips/aim_0_0.anim}
  aim_l45_0: {source: clips/aim_l45_0.anim}
  aim_l90_0: {source: clips/aim_l90_0.anim}
  aim_l135_0: {source: clips/aim_l135_0.anim}
  aim_r135_u45: {source: clips/aim_r135_u45.anim}
  aim_r90_u45: {source: clips/aim_r90_u45.anim}
  aim_r45_u45: {source: clips/aim_r45_u45.anim}
  aim_0_u45: {source: clips/aim_0_u45.anim}
  aim_l45_u45: {source: clips/aim_l45_u45.anim}
  aim_l90_u45: {source: clips/aim_l90_u45.anim}
  aim_l135_u45: {source: clips/aim_l135_u45.anim}
parameters:
  aim_yaw: {type: float, default: 0.0, min: -135.0, max: 135.0, description: "degrees, + is left"}
  aim_pitch: {type: float, default: 0.0, min: -45.0, max: 45.0, description: "degrees, + is up"}
nodes:
  aim_r135_d45_pose: {type: pose, clip: aim_r135_d45, time: 0.0}
  aim_r90_d45_pose: {type: pose, clip: aim_r90_d45, time: 0.0}
  aim_r45_d45_pose: {type: pose, clip: aim_r45_d45, time: 0.0}
  aim_0_d45_pose: {type: pose, clip: aim_0_d45, time: 0.0}
  aim_l45_d45_pose: {type: pose, clip: aim_l45_d45, time: 0.0}
  aim_l90_d45_pose: {type: pose, clip: aim_l90_d45, time: 0.0}
  aim_l135_d45_pose: {type: pose, clip: aim_l135_d45, time: 0.0}
  aim_r135_0_pose: {type: pose, clip: aim_r135_0, time: 0.0}
  aim_r90_0_pose: {type: pose, clip: aim_r90_0, time: 0.0}
  aim_r45_0_pose: {type: pose, clip: aim_r45_0, time: 0.0}
  aim_0_0_pose: {type: pose, clip: aim_0_0, time: 0.0}
  aim_l45_0_pose: {type: pose, clip: aim_l45_0, time: 0.0}
  aim_l90_0_pose: {type: pose, clip: aim_l90_0, time: 0.0}
  aim_l135_0_pose: {type: pose, clip: aim_l135_0, time: 0.0}
  aim_r135_u45_pose: {type: pose, clip: aim_r135_u45, time: 0.0}
  aim_r90_u45_pose: {type: pose, clip: aim_r90_u45, time: 0.0}
  aim_r45_u45_pose: {type: pose, clip: aim_r45_u45, time: 0.0}
  aim_0_u45_pose: {type: pose, clip: aim_0_u45, time: 0.0}
  aim_l45_u45_pose: {type: pose, clip: aim_l45_u45, time: 0.0}
  aim_l90_u45_pose: {type: pose, clip: aim_l90_u45, time: 0.0}
  aim_l135_u45_pose: {type: pose, clip: aim_l135_u45, time: 0.0}
  aim:
    type: blendspace
    x: aim_yaw
    y: aim_pitch
    samples:
      - {at: [-135, -45], input: aim_r135_d45_pose}
      - {at: [-90, -45], input: aim_r90_d45_pose}
      - {at: [-45, -45], input: aim_r45_d45_pose}
      - {at: [0, -45], input: aim_0_d45_pose}
      - {at: [45, -45], input: aim_l45_d45_pose}
      - {at: [90, -45], input: aim_l90_d45_pose}
      - {at: [135, -45], input: aim_l135_d45_pose}
      - {at: [-135, 0], input: aim_r135_0_pose}
      - {at: [-90, 0], input: aim_r90_0_pose}
      - {at: [-45, 0], input: aim_r45_0_pose}
      - {at: [0, 0], input: aim_0_0_pose}
      - {at: [45, 0], input: aim_l45_0_pose}
      - {at: [90, 0], input: aim_l90_0_pose}
      - {at: [135, 0], input: aim_l135_0_pose}
      - {at: [-135, 45], input: aim_r135_u45_pose}
      - {at: [-90, 45], input: aim_r90_u45_pose}
      - {at: [-45, 45], input: aim_r45_u45_pose}
      - {at: [0, 45], input: aim_0_u45_pose}
      - {at: [45, 45], input: aim_l45_u45_pose}
      - {at: [90, 45], input: aim_l90_u45_pose}
      - {at: [135, 45], input: aim_l135_u45_pose}
output: aim
