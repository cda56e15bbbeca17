# expect: unknown-node-type 10:13
# a misspelt node type
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  q: {type: disolve, a: p, b: p, t: 0.5}
output: q
