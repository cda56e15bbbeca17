# expect: conflicting-keys 17:24
# a state that plays a clip and a graph
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  m: {type: state_machine, machine: jump}
output: m
graphs:
  g: {nodes: {p: {type: clip, clip: walk}}, output: p}
machines:
  jump:
    initial: s
    states:
      s: {clip: stand, graph: g, final: true}
