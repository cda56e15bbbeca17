# yaml-language-server: $schema=../../../schemas/graph.schema.json
# A plain dissolve of two hold players: root.tx = (1 - t)·u + t·(10 + u) = u + 10·t.
graphrt: 1
name: blend
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
parameters:
  t: {type: float, default: 0.0, min: 0.0, max: 1.0}
  n: {type: int, default: 0, min: 0, max: 10}
  flag: {type: bool, default: false}
nodes:
  p1: {type: clip, clip: ramp1, end: hold}
  p2: {type: clip, clip: ramp2, end: hold}
  out: {type: dissolve, a: p1, b: p2, t: t}
output: out
