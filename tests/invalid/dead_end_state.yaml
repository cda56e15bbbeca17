# expect: dead-end-state 17:7
# a state with no way out that is not final
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [GO]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: idle
    states:
      idle: {clip: stand}
      land: {clip: walk, end: event}
    transitions:
      - {from: idle, on: GO, to: land}
