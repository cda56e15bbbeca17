# expect: unknown-node 11:29
# a dissolve input that names no node
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  walk_p: {type: clip, clip: walk}
  run_p: {type: clip, clip: stand}
  gait: {type: dissolve, a: wlak_p, b: run_p, t: 0.5}
output: gait
