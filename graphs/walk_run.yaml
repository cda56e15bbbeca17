# yaml-language-server: $schema=../schemas/graph.schema.json
# Walk <-> run, synchronised (the lecture's sync formulas). The two cycles differ in
# length (walk 1.05 s, run 0.70 s) and in where the left foot comes down (the clips'
# sync offsets: 0.0 s and 0.1 s). With sync: true the players stay in phase,
#   t_run = ((t_walk - o_walk) / d_walk * d_run + o_run) mod d_run,
# and their rates follow the blend factor f, so the feet land together at any speed.
# The character's speed is the weight-blended clip velocity lerp(f, 1.4, 3.5).
#   graphrt run graphs/walk_run.yaml --set speed=2.5 --duration 3
graphrt: 1
name: walk_run
description: Walk/run synchronised dissolve driven by the speed parameter.
rig: rigs/humanoid.skel
clips:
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
  speed: {type: float, default: 1.4, min: 1.4, max: 3.5, description: "forward speed, m/s"}
nodes:
  walk_p: {type: clip, clip: walk}
  run_p: {type: clip, clip: run}
  gait: {type: dissolve, a: walk_p, b: run_p, t: "clamp((speed - 1.4) / 2.1, 0, 1)", sync: true}
output: gait
