# expect: clip-range 6:18
# a cut reaching past the clip's end
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {range: [0.5, 9.0], source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  q: {type: clip, clip: walk}
  d: {type: dissolve, a: p, b: q, t: 0.5}
output: d
