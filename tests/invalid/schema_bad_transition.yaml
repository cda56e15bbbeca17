# expect: bad-value 14:18
# expect: bad-value 26:57
# expect: unknown-state 28:41
# a bad parameter and a bad transition are dropped: the expressions and `set:` naming
# the parameter are not judged, the later transitions keep their own lines, and no
# state is called unreachable for the dropped transition
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [JUMP_PRESS]
parameters:
  height: {type: flaot}
nodes:
  main: {type: state_machine, machine: jump}
output: main
machines:
  jump:
    initial: stand
    states:
      stand: {clip: stand}
      crouch: {clip: walk, rate: "height * 2", final: true}
      air: {clip: walk, on_enter: {set: {height: 1.0}}}
    transitions:
      - {from: stand, on: JUMP_PRESS, to: crouch, fade: -0.2}
      - {from: stand, when: "height > 1", to: air}
      - {from: air, on: JUMP_PRESS, to: lnad}
