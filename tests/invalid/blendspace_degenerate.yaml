# expect: blendspace-degenerate 13:5
# 2D samples all on one line cannot be triangulated
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  c: {type: clip, clip: walk}
  bs: {type: blendspace, x: 0.5, y: 0.5,
    samples: [{at: [0, 0], input: a}, {at: [1, 1], input: b}, {at: [2, 2], input: c}]}
output: bs
