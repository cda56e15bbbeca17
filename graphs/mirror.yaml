# yaml-language-server: $schema=../schemas/graph.schema.json
# Mirror: the hit clip is a flinch from a blow on the right shoulder; mirrored (left
# and right partners swapped, y and z rotations negated across the x = 0 plane) it is
# a flinch from the left. side = 0 plays the clip, side = 1 its mirror image.
#   graphrt run graphs/mirror.yaml --set side=1 --duration 0.7
graphrt: 1
name: mirror
description: A flinch from the right, and mirrored, from the left.
rig: rigs/humanoid.skel
clips:
  hit: {source: clips/hit.anim}
parameters:
  side: {type: float, default: 0.0, min: 0.0, max: 1.0, description: "0 hit from the right, 1 from the left"}
nodes:
  hit_p: {type: clip, clip: hit}
  mirrored: {type: mirror, input: hit_p}
  out: {type: dissolve, a: hit_p, b: mirrored, t: side}
output: out
