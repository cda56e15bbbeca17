# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Two clip players in one named sync group (clip `sync: NAME`): one shared phase.
graphrt: 1
name: named_sync
rig: tiny.skel
clips:
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
nodes:
  a: {type: clip, clip: loop1, sync: feet}
  b: {type: clip, clip: loop2, sync: feet}
  out: {type: dissolve, a: a, b: b, t: 0.5}
output: out
