# expect: asset-unreadable 6:19
# a clip file with a syntax error (the loader's diagnostic is quoted)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/broken.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
