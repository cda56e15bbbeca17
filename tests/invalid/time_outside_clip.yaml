# expect: time-outside-clip 10:77
# expect: time-outside-clip 11:88
# expect: time-outside-clip 11:115
# Marker and sync-offset times count from the start of the clip as played, 0 … duration
# (walk lasts 1 s; the cut [0.25, 0.75] lasts 0.5 s, and 0.6 is source time). The times at
# 0, 1 and 0.5 are inside.
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  walk: {source: ../data/valid/assets/walk.anim, markers: {step: [0.0, 1.0, 5.0]}}
  part: {source: ../data/valid/assets/walk.anim, range: [0.25, 0.75], markers: {step: [0.6, 0.5]}, sync: {offset: -0.1}}
nodes:
  p: {type: clip, clip: walk}
  q: {type: clip, clip: part}
  d: {type: dissolve, a: p, b: q, t: 0.5}
output: d
