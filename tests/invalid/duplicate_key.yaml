# expect: duplicate-key 10:3
# the node 'p' is defined twice
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  p: {type: clip, clip: walk}
output: p
