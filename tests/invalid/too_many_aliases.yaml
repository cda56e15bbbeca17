# expect: too-many-aliases 12:6
# limits: max_aliases=1
# more alias uses than the (lowered) alias limit
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: &n {type: clip, clip: stand}
  q: *n
  r: *n
output: p
