# expect: too-long-string 12:14
# limits: max_string=40
# a string longer than the (lowered) string limit
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
description: "a description well over forty characters long"
