# expect: unused-node 10:3
# a node nothing uses (a warning)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  spare: {type: clip, clip: walk}
output: p
