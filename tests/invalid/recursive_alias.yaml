# expect: recursive-alias 9:44
# an alias inside its own anchor
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: &loop {type: clip, clip: stand, more: *loop}
output: p
