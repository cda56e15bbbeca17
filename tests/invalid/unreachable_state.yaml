# expect: unreachable-state 16:7
# a state no transition leads to (a warning)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: idle
    states:
      idle: {clip: stand, final: true}
      orphan: {clip: walk, final: true}
