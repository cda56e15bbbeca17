# expect: no-rig 3:1
# no rig, and .anim clips cannot give one
graphrt: 1
clips:
  stand: {source: ../data/valid/assets/stand.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
