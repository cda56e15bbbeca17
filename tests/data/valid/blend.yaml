# yaml-language-server: $schema=../../../schemas/graph.schema.json
# A valid blend graph: a blendspace, a combine by masks, a pose with channel values,
# mirror and clamp.
graphrt: 1
name: blend
rig: assets/tiny.skel
clips:
  stand: {source: assets/stand.anim}
  walk: {source: assets/walk.anim}
  run: {source: assets/run.anim}
  wave: {source: assets/wave.anim}
parameters:
  speed: {type: float, default: 0.0, min: 0.0, max: 6.0}
  lift: {type: float, default: 0.5, min: 0.0, max: 1.0}
masks:
  left_arm: ["arm_l"]
nodes:
  stand_p: {type: clip, clip: stand}
  walk_p: {type: clip, clip: walk}
  run_p: {type: clip, clip: run}
  gait:
    type: blendspace
    x: speed
    samples:
      - {at: [0.0], input: stand_p}
      - {at: [1.4], input: walk_p}
      - {at: [3.5], input: run_p}
  wave_p: {type: clip, clip: wave, rate: "1 + lift"}
  arm_up: {type: pose, values: {arm_l.rz: 1.2}}
  upper: {type: combine, base: gait, parts: [{input: wave_p, mask: left_arm, weight: lift}, {input: arm_up, mask: ["arm_r"]}]}
  mirrored: {type: mirror, input: upper}
  limited: {type: clamp, input: mirrored}
output: limited
