# expect: clip-missing-channel 6:18
# a BVH clip that only moves the root (a warning)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  sway: {source: ../data/valid/assets/partial.bvh}
nodes:
  p: {type: clip, clip: sway}
output: p
