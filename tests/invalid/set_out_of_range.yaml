# expect: set-out-of-range 17:61
# an action sets a parameter outside its range
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  speed: {type: float, default: 0.0, min: 0.0, max: 6.0}
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: s
    states:
      s: {clip: stand, final: true, on_enter: {set: {speed: 10}}}
