# expect: expr-too-long 11:103
# an expression nested 70 deep (the limit is 64)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  g: {type: dissolve, a: a, b: b, t: "((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((0.5))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))"}
output: g
