# expect: asset-unreadable 6:19
# an .anim clip made for another rig (3 channels for 12 floats)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/three.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
