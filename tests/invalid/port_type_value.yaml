# expect: port-type 11:57
# a blend factor fed by a node (a pose) instead of a value
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  walk_p: {type: clip, clip: walk}
  run_p: {type: clip, clip: stand}
  gait: {type: dissolve, a: walk_p, b: run_p, t: "0.5 * walk_p"}
output: gait
