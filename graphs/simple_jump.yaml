# yaml-language-server: $schema=../schemas/graph.schema.json
# The lecture's simple jump: stand until JUMP_PRESS, play the jump clip (which lifts
# the root itself), back to stand at its END. Text form: simple_jump.txt.
#   graphrt run graphs/simple_jump.yaml --event 0.5:JUMP_PRESS --duration 2.5 --trace
graphrt: 1
name: simple_jump
description: stand --JUMP_PRESS--> jump --END--> stand
rig: rigs/humanoid.skel
clips:
  stand: {source: clips/stand.anim}
  jump: {source: clips/jump.anim}
events: [JUMP_PRESS]
nodes:
  main: {type: state_machine, machine: jump}
output: main
machines:
  jump:
    initial: stand
    states:
      stand: {clip: stand}
      jump: {clip: jump, end: event}
    transitions:
      - {from: stand, on: JUMP_PRESS, to: jump}
      - {from: jump, on: END, to: stand}
