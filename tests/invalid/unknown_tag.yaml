# expect: unknown-tag 9:25
# a Python object tag: never constructed
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: !!python/object:os.system stand}
output: p
