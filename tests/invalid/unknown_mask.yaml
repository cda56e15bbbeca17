# expect: unknown-mask 13:56
# a combine part names a mask that does not exist
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
masks:
  upper_body: ["arm_*"]
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  c: {type: combine, base: a, parts: [{input: b, mask: upper_bdy}]}
output: c
