# expect: file-missing 6:19
# a clip file that does not exist
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stnad.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
