# expect: unknown-state 13:14
# an initial state that does not exist
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  main: {type: state_machine, machine: jump}
output: main
machines:
  jump:
    initial: stnad
    states:
      stand: {clip: stand, final: true}
