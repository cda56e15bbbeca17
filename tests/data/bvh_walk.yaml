# yaml-language-server: $schema=../../schemas/graph.schema.json
# A graph on a real motion-capture file: CMU subject 12 trial 1, a steady walk
# (../shared/data/bvh/cmu_12_01_walk.bvh beside the checkout; not copied into the project,
# so this graph lives under tests/, not graphs/). The clip's root travel and yaw are
# extracted into the mover channels (root_motion: extract): the clip plays on a
# treadmill and the mover, moving by root motion only, carries the character along the
# path the feet walked.
#   graphrt validate tests/data/bvh_walk.yaml --root ../shared/data
#   graphrt run tests/data/bvh_walk.yaml --root ../shared/data --duration 4.3 --out walk.npz
# Tests do not rely on that layout: tests/shared_documents.py writes a copy naming the
# capture where tests/conftest.py finds it (GRAPHRT_SHARED_DATA).
graphrt: 1
name: bvh_walk
description: CMU 12_01 walk with root motion extracted into the mover.
rig: {source: ../../../shared/data/bvh/cmu_12_01_walk.bvh, scale: 0.056444}
clips:
  walk:
    source: ../../../shared/data/bvh/cmu_12_01_walk.bvh
    scale: 0.056444
    root_motion: extract
nodes:
  walk_p: {type: clip, clip: walk}
output: walk_p
mover:
  speed: 0.0
  root_motion: true
