# expect: recursive-include 16:40
# a subgraph that uses itself through another one
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  main: {type: graph, graph: outer}
output: main
graphs:
  outer:
    nodes: {inner: {type: graph, graph: inner}}
    output: inner
  inner:
    nodes: {back: {type: graph, graph: outer}}
    output: back
