# expect: complex-key 10:5
# a mapping key that is a list
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  ? [a, b]
  : {type: clip, clip: walk}
output: p
