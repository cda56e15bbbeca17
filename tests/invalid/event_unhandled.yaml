# expect: event-unhandled 8:14
# a declared event no transition handles (a warning)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [GO, WAVE]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: idle
    states:
      idle: {clip: stand}
      walking: {clip: walk, final: true}
    transitions:
      - {from: idle, on: GO, to: walking}
