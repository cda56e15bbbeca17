"""The runtime: compiled graphs (`graph.load`) and instance sets stepping them.

    graph = graphrt.load("graphs/jump.yaml")      # graphrt.runtime.graph.load
    crowd = graph.instantiate(count=1000)         # graphrt.runtime.instances.InstanceSet
    frame = crowd.update(1 / 60)                  # graphrt.runtime.instances.Frame

Modules: `graph` (load, CompiledGraph), `compiler` + `schedule` (document → scopes of
ops), `instances` (the public InstanceSet), `state` (per-instance arrays), `advance`
(players and sync over an update), `machines` (events, transitions, fades),
`evaluate` (the pose phase with pruning), `events` and `trace` (what the host sees).
Node math lives in `blend`, `blendspace`, `players`, `sync`, `mover`, `rootmotion`.
"""
