# expect: event-never-sent 20:26
# END from a looping clip never arrives (a warning)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [GO]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: idle
    states:
      idle: {clip: stand}
      walking: {clip: walk}
    transitions:
      - {from: idle, on: GO, to: walking}
      - {from: idle, on: END, to: walking}
      - {from: walking, on: GO, to: idle}
