# yaml-language-server: $schema=../../../schemas/graph.schema.json
# END chains with carry-over, scripted events, a global transition; no fades.
# root.tx of the pose = clip base + local time (see make_fixtures.py).
graphrt: 1
name: chain
rig: tiny.skel
clips:
  loop1: {source: clips/loop1.anim}
  odd37: {source: clips/odd37.anim}
  odd61: {source: clips/odd61.anim}
  odd29: {source: clips/odd29.anim}
events: [GO, BACK, NOTHING]
nodes:
  main: {type: state_machine, machine: chain}
output: main
machines:
  chain:
    initial: idle
    states:
      idle: {clip: loop1}
      a: {clip: odd37, end: event}
      b: {clip: odd61, end: event, rate: 2.0}
      c: {clip: odd29, end: event}
    transitions:
      - {from: idle, on: GO, to: a}
      - {from: a, on: END, to: b}
      - {from: b, on: END, to: c}
      - {from: c, on: END, to: idle}
      - {from: "*", on: BACK, to: idle}
