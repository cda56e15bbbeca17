# expect: expr-type 20:29
# a number where a condition is needed
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0}
nodes:
  m: {type: state_machine, machine: loco}
output: m
machines:
  loco:
    initial: idle
    states:
      idle: {clip: stand}
      walking: {clip: walk}
    transitions:
      - {from: idle, when: "speed", to: walking}
      - {from: walking, when: "speed < 0.1", to: idle}
