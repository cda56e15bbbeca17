# expect: unknown-state 19:43
# a transition to a misspelt state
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
      crouch: {clip: walk, final: true}
    transitions:
      - {from: stand, on: JUMP_PRESS, to: crouhc}
      - {from: stand, when: "false", to: crouch}
