# expect: too-many-values 12:28
# limits: max_values=20
# more values than the (lowered) value limit
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
events: [A, B, C, D, E, F, G, H]
