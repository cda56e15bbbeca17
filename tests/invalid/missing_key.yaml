# expect: missing-key 9:6
# a clip node without its clip
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, rate: 1.0}
output: p
