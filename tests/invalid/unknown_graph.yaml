# expect: unknown-graph 9:30
# a graph node names no subgraph
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  loco: {type: graph, graph: locomotoin}
output: loco
graphs:
  locomotion: {nodes: {p: {type: clip, clip: walk}}, output: p}
