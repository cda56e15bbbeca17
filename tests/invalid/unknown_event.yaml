# expect: unknown-event 20:27
# a transition on a misspelt event
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [JUMP_PRESS]
nodes:
  main: {type: state_machine, machine: jump}
output: main
machines:
  jump:
    initial: stand
    states:
      stand: {clip: stand}
      up: {clip: walk, final: true}
    transitions:
      - {from: stand, on: JUMP_PRESS, to: up}
      - {from: stand, on: JUMP_PRES, to: up}
