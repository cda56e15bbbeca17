# expect: empty-range 9:29
# min above max
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, min: 6.0, max: 0.0}
nodes:
  p: {type: clip, clip: stand, rate: speed}
output: p
