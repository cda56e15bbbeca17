# yaml-language-server: $schema=../../../schemas/graph.schema.json
# on_enter / on_exit actions: set parameters, send events, launch the mover.
graphrt: 1
name: actions
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  ramp05: {source: clips/ramp05.anim}
  loop1: {source: clips/loop1.anim}
  loop2: {source: clips/loop2.anim}
  odd37: {source: clips/odd37.anim}
parameters:
  count: {type: float, default: 0.0, min: 0.0, max: 100.0}
  landing: {type: bool, default: false}
  speed: {type: float, default: 0.0, min: 0.0, max: 5.0}
events: [GO, PING]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: s0
    states:
      s0: {clip: loop1, on_exit: {set: {count: "count + 1"}}}
      s1: {clip: odd37, end: event, on_enter: {set: {landing: true}, send: [PING], launch: 4.0}}
      s2: {clip: loop2, on_enter: {set: {speed: 2.5}}}
    transitions:
      - {from: s0, on: GO, to: s1}
      - {from: s1, on: PING, to: s2}
      - {from: s2, when: "time_in_state > 0.5", to: s0}
mover:
  speed: speed
