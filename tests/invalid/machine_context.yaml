# expect: machine-context 11:43
# phase used in a top-level node
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  g: {type: dissolve, a: a, b: b, t: "1 - phase"}
output: g
