# expect: path-outside-roots 4:6
# a rig path that climbs out of the allowed roots: refused, never read
graphrt: 1
rig: ../../../../../../etc/hero.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
nodes:
  p: {type: clip, clip: stand}
output: p
