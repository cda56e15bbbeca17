# yaml-language-server: $schema=../schemas/graph.schema.json
# The lecture's first blend: a cross dissolve from standing to walking.
# blend = 0 gives the stand clip, blend = 1 the walk, in between a dissolve of the two
# (floats lerp, angles the short way).
#   graphrt run graphs/stand_walk.yaml --set blend=0.5 --duration 2
graphrt: 1
name: stand_walk
description: Cross dissolve from the stand clip to the walk clip.
rig: rigs/humanoid.skel
clips:
  stand: {source: clips/stand.anim}
  walk: {source: clips/walk.anim, velocity: 1.4}
parameters:
  blend: {type: float, default: 0.0, min: 0.0, max: 1.0, description: "0 stand, 1 walk"}
nodes:
  stand_p: {type: clip, clip: stand}
  walk_p: {type: clip, clip: walk}
  out: {type: dissolve, a: stand_p, b: walk_p, t: blend}
output: out
