# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Transition priority: local before global, first match in document order, on + when.
graphrt: 1
name: priority
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
parameters:
  flag: {type: bool, default: false}
  go: {type: float, default: 0.0, min: 0.0, max: 1.0}
events: [E1, E2, E3, RESET, SYNC]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: s0
    states:
      s0: {clip: loop1}
      x: {clip: ramp1, end: hold}
      y: {clip: ramp2, end: hold}
      z: {clip: odd37, end: hold}
      w: {clip: loop2}
    transitions:
      - {from: "*", on: E1, to: z}
      - {from: s0, on: E1, to: x}
      - {from: s0, on: E2, to: x}
      - {from: s0, on: E2, to: y}
      - {from: s0, on: E3, to: x, when: flag}
      - {from: s0, on: E3, to: y}
      - {from: s0, when: "go > 0.5", to: z}
      - {from: s0, on: SYNC, to: w, sync: true}
      - {from: x, when: "phase >= 0.5", to: y}
      - {from: "*", on: RESET, to: s0}
