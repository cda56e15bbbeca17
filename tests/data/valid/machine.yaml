# yaml-language-server: $schema=../../../schemas/graph.schema.json
# A valid document using machines: clip states, a subgraph state, a nested machine,
# a global transition, conditions on parameters and time_in_state, on_enter actions.
graphrt: 1
name: machine
rig: assets/tiny.skel
clips:
  stand: {source: assets/stand.anim}
  walk: {source: assets/walk.anim, sync: {offset: 0.1}, velocity: 1.4, markers: {step: [0.25, 0.75]}}
  run: {source: assets/run.anim, velocity: 3.5}
  wave: {source: assets/wave.anim}
parameters:
  speed: {type: float, default: 0.0, min: 0.0, max: 6.0}
  waving: {type: bool, default: false}
events: [WAVE, DIE]
nodes:
  main: {type: state_machine, machine: top}
output: main
graphs:
  locomotion:
    nodes:
      walk_p: {type: clip, clip: walk, sync: gait}
      run_p: {type: clip, clip: run, sync: gait}
      gait: {type: dissolve, a: walk_p, b: run_p, t: "clamp((speed - 1.4) / 2.1, 0, 1)", sync: true}
    output: gait
machines:
  top:
    initial: idle
    states:
      idle: {clip: stand}
      moving: {graph: locomotion}
      greeting: {machine: greet}
      dead: {clip: stand, final: true}
    transitions:
      - {from: idle, when: "speed > 0.1", to: moving, fade: 0.2}
      - {from: moving, when: "speed < 0.1 and time_in_state > 0.3", to: idle, fade: 0.2}
      - {from: idle, on: WAVE, to: greeting}
      - {from: greeting, on: END, to: idle, fade: 0.1}
      - {from: "*", on: DIE, to: dead, fade: 0.1}
  greet:
    initial: raise
    states:
      raise: {clip: wave, end: event, on_enter: {set: {waving: true}}}
      lower: {clip: wave, rate: -1.0, end: event, on_exit: {set: {waving: false}}}
      done: {final: true}
    transitions:
      - {from: raise, on: END, to: lower}
      - {from: lower, on: END, to: done}
