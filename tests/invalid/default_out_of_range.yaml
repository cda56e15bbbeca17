# expect: default-out-of-range 9:33
# a default above the parameter's max
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 9.0, min: 0.0, max: 6.0}
nodes:
  p: {type: clip, clip: stand, rate: speed}
output: p
