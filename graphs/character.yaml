# yaml-language-server: $schema=../schemas/graph.schema.json
# A character that combines blenders and machines:
# - on the ground it plays the locomotion subgraph (a synced stand/walk/run blend
#   space, with the body-turn lean added), a graph as one state;
# - JUMP_PRESS enters a nested air machine (takeoff -> float -> land), which launches
#   the mover; reaching its final state makes the air state send END, back to ground;
# - HIT from anywhere (a global transition, also from inside the air machine: the
#   event bubbles up from the nested machine) plays the flinch; DIE falls down dead
#   (a final state whose on_enter sets speed to 0, so the mover stops).
#   graphrt run graphs/character.yaml --set speed=1.4 --event 1:JUMP_PRESS --event 3:HIT --duration 5 --trace
graphrt: 1
name: character
description: Locomotion, a nested air machine and global HIT/DIE transitions.
rig: rigs/humanoid.skel
clips:
  stand: {source: clips/stand.anim, velocity: 0.0}
  walk:
    source: clips/walk.anim
    velocity: 1.4
    sync: {offset: 0.0}
    markers: {left_foot_down: [0.0], right_foot_down: [0.525]}
  run:
    source: clips/run.anim
    velocity: 3.5
    sync: {offset: 0.1}
    markers: {left_foot_down: [0.1], right_foot_down: [0.45]}
  turn_left: {source: clips/turn_left.anim}
  takeoff: {source: clips/takeoff.anim}
  float: {source: clips/float.anim}
  land: {source: clips/land.anim}
  hit: {source: clips/hit.anim}
  dead: {source: clips/dead.anim}
parameters:
  speed: {type: float, default: 0.0, min: 0.0, max: 3.5, description: "wanted speed, m/s"}
  turn: {type: float, default: 0.0, min: -1.0, max: 1.0, description: "turn rate and lean, + left"}
events: [JUMP_PRESS, HIT, DIE]
nodes:
  main: {type: state_machine, machine: character}
output: main
graphs:
  locomotion:
    description: Synced stand/walk/run by speed, leaning into left turns.
    nodes:
      stand_p: {type: clip, clip: stand}
      walk_p: {type: clip, clip: walk}
      run_p: {type: clip, clip: run}
      gait:
        type: blendspace
        x: speed
        sync: true
        samples:
          - {at: [0.0], input: stand_p}
          - {at: [1.4], input: walk_p}
          - {at: [3.5], input: run_p}
      lean_pose: {type: pose, clip: turn_left, time: 0.0}
      walk_pose: {type: pose, clip: walk, time: 0.0}
      lean_delta: {type: subtract, a: lean_pose, b: walk_pose}   # a constant lean
      leaning: {type: add_scale, base: gait, delta: lean_delta, f: "clamp(turn, 0, 1) * clamp(speed / 1.4, 0, 1)"}
    output: leaning
machines:
  character:
    initial: ground
    states:
      ground: {graph: locomotion}
      air: {machine: air}
      hit: {clip: hit, end: event}
      dead: {clip: dead, end: hold, final: true, on_enter: {set: {speed: 0.0}}}
    transitions:
      - {from: ground, on: JUMP_PRESS, to: air, fade: 0.1}
      - {from: air, on: END, to: ground, fade: 0.2}
      - {from: hit, on: END, to: ground, fade: 0.3}
      - {from: "*", on: HIT, to: hit, fade: 0.05}
      - {from: "*", on: DIE, to: dead, fade: 0.1}
  air:
    initial: takeoff
    states:
      takeoff: {clip: takeoff, end: event, on_enter: {launch: 3.6}}
      float: {clip: float, end: hold}
      land: {clip: land, end: event}
      landed: {clip: stand, final: true}
    transitions:
      - {from: takeoff, on: END, to: float}
      - {from: float, on: NEAR_GROUND, to: land}
      - {from: land, on: END, to: landed}
mover:
  speed: speed          # the wanted speed (= the blend space's blended clip velocity on the ground, and kept in the air)
  turn_rate: turn
  acceleration: 4.0
  deceleration: 6.0
