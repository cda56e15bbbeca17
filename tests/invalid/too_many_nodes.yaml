# expect: too-many-nodes 4:1
# limits: max_graph_nodes=1
# more nodes than the (lowered) node limit
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  p: {type: clip, clip: stand}
  q: {type: clip, clip: walk}
output: p
