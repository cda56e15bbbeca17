# expect: blendspace-duplicate 13:74
# two samples at the same point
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
  bs: {type: blendspace, x: speed, samples: [{at: [1.0], input: a}, {at: [1.0], input: b}]}
output: bs
