# expect: too-large 0:0
# limits: max_bytes=300
# a file over the size limit (lowered here by the limits line)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
# padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding # padding 
