# expect: unknown-machine 9:40
# a state_machine node names no machine
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  main: {type: state_machine, machine: jmup}
output: main
machines:
  jump:
    initial: s
    states: {s: {clip: stand, final: true}}
