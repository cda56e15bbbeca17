# yaml-language-server: $schema=../schemas/graph.schema.json
# Locomotion with the character mover. A 1D blend space over speed blends stand (0 m/s),
# walk (1.4 m/s) and run (3.5 m/s), all in phase (sync: true). The clips animate on a
# treadmill; the mover carries the character: with no mover speed given it moves at
# the blended clip velocity (so at speed = 1.4 it covers 1.4 m per second), limited by
# the acceleration and deceleration, and turns at turn_rate (rad/s, + turns left).
#   graphrt run graphs/locomotion.yaml --set speed=2 --set turn_rate=0.5 --duration 4
graphrt: 1
name: locomotion
description: Stand/walk/run blend space moved by the character mover.
rig: rigs/humanoid.skel
clips:
  stand: {source: clips/stand.anim, velocity: 0.0}
  walk:
    source: clips/walk.anim
    velocity: 1.4
    sync: {offset: 0.0}
    markers: {left_foot_down: [0.0], right_foot_down: [0.525]}
  run:
    source: clips/run.anim
    velocity: 3.5
    sync: {offset: 0.1}
    markers: {left_foot_down: [0.1], right_foot_down: [0.45]}
parameters:
  speed: {type: float, default: 0.0, min: 0.0, max: 3.5, description: "wanted speed, m/s"}
  turn_rate: {type: float, default: 0.0, min: -2.0, max: 2.0, description: "rad/s, + turns left"}
nodes:
  stand_p: {type: clip, clip: stand}
  walk_p: {type: clip, clip: walk}
  run_p: {type: clip, clip: run}
  gait:
    type: blendspace
    x: speed
    sync: true
    samples:
      - {at: [0.0], input: stand_p}
      - {at: [1.4], input: walk_p}
      - {at: [3.5], input: run_p}
output: gait
mover:
  turn_rate: turn_rate
  acceleration: 4.0
  deceleration: 6.0
  max_turn_rate: 2.0
