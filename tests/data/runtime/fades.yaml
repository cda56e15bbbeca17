# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Fades, interruption from a frozen snapshot, the outgoing side's END during a fade.
graphrt: 1
name: fades
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
events: [GO, QUICK, BACK, SMOOTH]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: a
    states:
      a: {clip: loop1}
      b: {clip: loop2}
      c: {clip: ramp2, end: hold}
      e: {clip: odd37, end: event}
    transitions:
      - {from: a, on: GO, to: b, fade: 0.5}
      - {from: a, on: SMOOTH, to: b, fade: 0.5, curve: smoothstep}
      - {from: b, on: GO, to: c, fade: 0.5}
      - {from: a, on: QUICK, to: e}
      - {from: e, on: GO, to: a, fade: 1.0}
      - {from: e, on: END, to: c}
      - {from: "*", on: BACK, to: a}
