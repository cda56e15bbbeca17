# expect: unknown-channel 9:43
# pose values naming a channel the rig lacks
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: pose, values: {arm_l.rz: 0.3, arm_l.rq: 0.3}}
output: p
