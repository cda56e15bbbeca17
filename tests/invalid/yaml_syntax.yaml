# expect: yaml-syntax 10:7
# a flow mapping that is never closed
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand
output: p
