# expect: port-type 11:28
# a pose input fed by a parameter
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0}
nodes:
  m: {type: mirror, input: speed}
output: m
