# expect: mask-empty 11:66
# a glob that matches no joint or channel
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  c: {type: combine, base: a, parts: [{input: b, mask: ["arm_l", "amr_r*"]}]}
output: c
