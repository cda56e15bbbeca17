# expect: dataflow-cycle 9:28
# two mirror nodes feeding each other
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: mirror, input: b}
  b: {type: mirror, input: a}
output: a
