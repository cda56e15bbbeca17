# expect: expr-arity 13:39
# clamp with two arguments
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  g: {type: dissolve, a: a, b: b, t: "clamp(speed, 0)"}
output: g
