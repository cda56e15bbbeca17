# expect: unknown-parameter 17:57
# an on_enter set of a misspelt parameter
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
parameters:
  landing: {type: bool, default: false}
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: land
    states:
      land: {clip: stand, final: true, on_enter: {set: {landng: true}}}
