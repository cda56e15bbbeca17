# expect: no-rig 7:1
# expect: unknown-clip 11:25
# expect: expr-syntax 11:44
# expect: unknown-key 13:1
# an unknown top-level key does not hide the other problems: no rig, a misspelt clip,
# an expression that does not parse
graphrt: 1
clips:
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: wlk, rate: "speed +"}
output: p
colour: blue
