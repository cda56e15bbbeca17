# expect: wrong-type 12:10
# expect: unknown-mask 16:81
# expect: unknown-node-type 21:20
# a subgraph whose only node has an unknown type is dropped with it (the graph node
# naming it is not told 'unknown graph'); a mask with the wrong type is dropped (the
# part naming it is not told 'unknown mask'), a misspelt mask is
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
masks:
  upper: "arm_*"
nodes:
  a: {type: clip, clip: stand}
  g: {type: graph, graph: loco}
  c: {type: combine, base: a, parts: [{input: g, mask: upper}, {input: a, mask: uper}]}
output: c
graphs:
  loco:
    nodes:
      only: {type: blend, input: a}
    output: only
