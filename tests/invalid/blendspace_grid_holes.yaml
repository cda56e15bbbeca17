# expect: blendspace-grid-holes 12:5
# a 3D blendspace needs a sample at every grid point
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  bs: {type: blendspace, x: 0.5, y: 0.5, z: 0.5,
    samples: [{at: [0, 0, 0], input: a}, {at: [1, 0, 0], input: b}, {at: [0, 1, 0], input: a}, {at: [0, 0, 1], input: b}]}
output: bs
