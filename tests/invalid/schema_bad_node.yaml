# expect: unknown-clip 16:25
# expect: wrong-type 17:40
# expect: unknown-name 19:41
# a node with a wrong field (`t: [0.5]`) is dropped from the other checks: the node
# naming it is not also told of an unknown node, its inputs are not unused; the
# document's other problems (a misspelt clip, a misspelt parameter) are found
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0}
nodes:
  a: {type: clip, clip: stand}
  b: {type: clip, clip: wakl}
  mix: {type: dissolve, a: a, b: b, t: [0.5]}
  turned: {type: mirror, input: mix}
  top: {type: scale, input: turned, f: "sped * 2"}
output: top
