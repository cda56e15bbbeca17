# expect: clip-unknown-channel 7:18
# expect: clip-missing-channel 7:18
# a BVH clip of another skeleton (it animates 'tail', lacks the arms)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  sway: {source: ../data/valid/assets/other_rig.bvh}
nodes:
  p: {type: clip, clip: sway}
output: p
