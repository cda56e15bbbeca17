# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Two loops of 1 s and 2 s kept in phase by a synced dissolve.
graphrt: 1
name: sync
rig: tiny.skel
clips:
  loop1: {source: clips/loop1.anim, sync: {offset: 0.25}, velocity: 1.0}
  loop2: {source: clips/loop2.anim, sync: {offset: 0.5}, velocity: 3.0}
parameters:
  t: {type: float, default: 0.5, min: 0.0, max: 1.0}
nodes:
  walk: {type: clip, clip: loop1}
  run: {type: clip, clip: loop2}
  out: {type: dissolve, a: walk, b: run, t: t, sync: true}
output: out
mover: {}
