# expect: expr-syntax 13:63
# an unclosed parenthesis in an expression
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
  g: {type: dissolve, a: a, b: b, t: "clamp((speed - 1.4 / 2.0, 0, 1)"}
output: g
