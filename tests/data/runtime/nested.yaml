# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Nested machines: bubbling, global transitions at each level, final -> END, history.
graphrt: 1
name: nested
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
events: [JUMP, JUMP_H, LEAVE, HIT, PING, ZAP, NEXT]
nodes:
  main: {type: state_machine, machine: top}
output: main
machines:
  top:
    initial: ground
    states:
      ground: {clip: loop1}
      air: {machine: air}
      air_h: {machine: air2, history: true}
      done: {clip: ramp1, end: hold, final: true}
    transitions:
      - {from: ground, on: JUMP, to: air}
      - {from: ground, on: JUMP_H, to: air_h}
      - {from: air, on: END, to: ground}
      - {from: air_h, on: LEAVE, to: ground}
      - {from: air, on: PING, to: done}
      - {from: "*", on: HIT, to: ground}
  air:
    initial: up
    states:
      up: {clip: odd37, end: event}
      high: {clip: loop2}
      fin: {clip: ramp05, end: hold, final: true}
    transitions:
      - {from: up, on: END, to: high}
      - {from: high, on: PING, to: fin}
      - {from: "*", on: ZAP, to: fin}
  air2:
    initial: p
    states:
      p: {clip: loop1}
      q: {clip: loop2}
    transitions:
      - {from: p, on: NEXT, to: q}
      - {from: q, on: NEXT, to: p}
