# yaml-language-server: $schema=../../../schemas/graph.schema.json
# Every node type wired end to end on the tiny rig (tests/test_runtime.py).
graphrt: 1
name: all_nodes
rig: tiny.skel
clips:
  ramp1: {source: clips/ramp1.anim}
  ramp2: {source: clips/ramp2.anim}
  loop1: {source: clips/loop1.anim, velocity: 1.0}
  loop2: {source: clips/loop2.anim, velocity: 3.0}
  odd37: {source: clips/odd37.anim}
parameters:
  t: {type: float, default: 0.5, min: 0.0, max: 1.0}
  s: {type: float, default: 0.25, min: 0.0, max: 1.0}
  u: {type: float, default: 0.75, min: 0.0, max: 1.0}
  f: {type: float, default: 0.5, min: -2.0, max: 2.0}
  x: {type: float, default: 0.5, min: -1.0, max: 2.0}
  y: {type: float, default: 0.5, min: -1.0, max: 2.0}
  w: {type: float, default: 1.0, min: 0.0, max: 1.0}
  flag: {type: bool, default: false}
events: [SWITCH]
masks:
  arms: ["arm_*"]
nodes:
  p1: {type: clip, clip: ramp1, end: stop}
  p2: {type: clip, clip: ramp2, end: hold, rate: "1 + t"}
  p3: {type: clip, clip: loop1, rate: -1}
  p4: {type: clip, clip: loop2, paused: flag}
  p5: {type: clip, clip: odd37, end: event, start: 0.1}
  rest: {type: pose, rest: true}
  frame: {type: pose, clip: ramp2, time: 0.5}
  posed: {type: pose, values: {spine.rx: 0.4, arm_l.rz: "x"}}
  dis: {type: dissolve, a: p1, b: p2, t: t}
  synced: {type: dissolve, a: p3, b: p4, t: t, sync: true}
  delta: {type: subtract, a: posed, b: rest}
  added: {type: add, a: dis, b: delta}
  scaled: {type: scale, input: delta, f: f}
  layered: {type: add_scale, base: synced, delta: delta, f: f}
  bi: {type: bilinear, inputs: [p1, p2, p3, p4], s: s, t: t}
  tri: {type: trilinear, inputs: [p1, p2, p3, p4, p5, frame, posed, rest], s: s, t: t, u: u}
  line: {type: blendspace, x: x, samples: [{at: [0.0], input: p1}, {at: [0.5], input: p2}, {at: [1.0], input: p3}]}
  grid:
    type: blendspace
    x: x
    y: y
    samples:
      - {at: [0, 0], input: p1}
      - {at: [1, 0], input: p2}
      - {at: [0, 1], input: p3}
      - {at: [1, 1], input: p4}
  scattered:
    type: blendspace
    x: x
    y: y
    samples:
      - {at: [0, 0], input: p1}
      - {at: [1, 0], input: p2}
      - {at: [0.3, 1], input: p3}
  sub: {type: graph, graph: layer}
  comb:
    type: combine
    base: added
    parts:
      - {input: bi, mask: arms, weight: w}
      - {input: tri, mask: ["spine"], weight: 0.5}
  mixed: {type: dissolve, a: comb, b: line, t: s}
  mixed2: {type: dissolve, a: grid, b: scattered, t: u}
  mixed3: {type: dissolve, a: mixed, b: mixed2, t: 0.5}
  mixed4: {type: add_scale, base: mixed3, delta: scaled, f: 0.5}
  mixed5: {type: dissolve, a: mixed4, b: sub, t: 0.3}
  mirrored: {type: mirror, input: mixed5}
  machine: {type: state_machine, machine: m}
  mixed6: {type: dissolve, a: mirrored, b: machine, t: t}
  out: {type: clamp, input: mixed6}
output: out
graphs:
  layer:
    nodes:
      a: {type: clip, clip: loop1}
      b: {type: clip, clip: loop2}
      ab: {type: dissolve, a: a, b: b, t: "clamp(x, 0, 1)"}
    output: ab
machines:
  m:
    initial: one
    states:
      one: {clip: ramp1, end: event}
      two: {graph: layer}
    transitions:
      - {from: one, on: END, to: two, fade: 0.2}
      - {from: two, on: SWITCH, to: one, fade: 0.1, curve: smoothstep}
