# expect: needs-mover 21:20
# expect: needs-mover 26:26
# expect: needs-mover 23:39
# NEAR_GROUND comes from the mover and launch: sets its speed: without a mover: the
# machine never leaves `rise` (warnings; HIT_WALL is declared: the host sends it)
graphrt: 1
rig: ../data/valid/assets/tiny.skel
clips:
  stand: {source: ../data/valid/assets/stand.anim}
  walk: {source: ../data/valid/assets/walk.anim}
events: [GO, HIT_WALL]
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: idle
    states:
      rise:
        clip: walk
        on_enter: {launch: 3.0}
      idle: {clip: stand}
      bumped: {clip: stand, on_exit: {launch: 1.0}}
    transitions:
      - {from: idle, on: GO, to: rise}
      - {from: rise, on: NEAR_GROUND, to: idle}
      - {from: idle, on: HIT_WALL, to: bumped}
      - {from: bumped, on: GO, to: idle}
