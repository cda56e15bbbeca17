# expect: unknown-node 10:9
# the output names no node
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  walk_p: {type: clip, clip: walk}
output: wlak_p
