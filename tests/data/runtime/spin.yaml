# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Two states whose conditions are always true: at most 8 transitions per update.
graphrt: 1
name: spin
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
parameters:
  on: {type: bool, default: false}
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: p
    states:
      p: {clip: loop1}
      q: {clip: loop2}
    transitions:
      - {from: p, when: "on", to: q}
      - {from: q, when: "on", to: p}
