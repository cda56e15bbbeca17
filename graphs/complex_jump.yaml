# yaml-language-server: $schema=../schemas/graph.schema.json
# The lecture's complex jump, exactly as in its text form (complex_jump.txt):
#   stand {JUMP_PRESS stand2crouch}  stand2crouch {JUMP_RELEASE hop END crouch}
#   crouch {JUMP_RELEASE takeoff}    takeoff {END float}   hop {END float}
#   float {NEAR_GROUND land}         land {END stand}
# Pressing starts a crouch; releasing early hops, holding on crouches until release,
# then takes off. Entering takeoff or hop launches the mover upwards (launch: m/s);
# gravity brings it down, and the mover sends NEAR_GROUND when it falls below 0.3 m
# above the ground, which lands the character. No fades: the lecture's transitions
# are instantaneous, and each clip's end pose is the next clip's first.
#   graphrt run graphs/complex_jump.yaml --event 0.2:JUMP_PRESS --event 0.9:JUMP_RELEASE --duration 3 --trace
graphrt: 1
name: complex_jump
description: The lecture's complex jump, with the mover's NEAR_GROUND.
rig: rigs/humanoid.skel
clips:
  stand: {source: clips/stand.anim}
  stand2crouch: {source: clips/stand2crouch.anim}
  crouch: {source: clips/crouch.anim}
  takeoff: {source: clips/takeoff.anim}
  hop: {source: clips/hop.anim}
  float: {source: clips/float.anim}
  land: {source: clips/land.anim}
events: [JUMP_PRESS, JUMP_RELEASE]
nodes:
  main: {type: state_machine, machine: jump}
output: main
machines:
  jump:
    initial: stand
    states:
      stand: {clip: stand}
      stand2crouch: {clip: stand2crouch, end: event}
      crouch: {clip: crouch}
      takeoff: {clip: takeoff, end: event, on_enter: {launch: 3.6}}
      hop: {clip: hop, end: event, on_enter: {launch: 2.8}}
      float: {clip: float, end: hold}
      land: {clip: land, end: event}
    transitions:
      - {from: stand, on: JUMP_PRESS, to: stand2crouch}
      - {from: stand2crouch, on: JUMP_RELEASE, to: hop}
      - {from: stand2crouch, on: END, to: crouch}
      - {from: crouch, on: JUMP_RELEASE, to: takeoff}
      - {from: takeoff, on: END, to: float}
      - {from: hop, on: END, to: float}
      - {from: float, on: NEAR_GROUND, to: land}
      - {from: land, on: END, to: stand}
mover:
  speed: 0.0
  gravity: 9.81
  near_ground: 0.3
