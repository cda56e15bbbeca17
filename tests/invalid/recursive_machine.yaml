# expect: recursive-include 16:20
# a machine nested in one of its own states
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
nodes:
  main: {type: state_machine, machine: top}
output: main
machines:
  top:
    initial: a
    states:
      a: {clip: stand}
      b: {machine: top}
    transitions:
      - {from: a, when: "true", to: b}
      - {from: b, when: "time_in_state > 1", to: a}
