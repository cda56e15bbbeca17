# expect: blendspace-arity 18:14
# a 1D blendspace with a 2D sample
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: walk}
  bs:
    type: blendspace
    x: speed
    samples:
      - {at: [0.0], input: a}
      - {at: [1.0, 0.0], input: b}
output: bs
