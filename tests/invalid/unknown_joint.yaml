# expect: unknown-joint 7:21
# an inline rig joint whose parent is misspelt
graphrt: 1
rig:
  joints:
    hips: {channels: [tx, ty, tz, rx, ry, rz]}
    spine: {parent: hisp, offset: [0, 0.2, 0], channels: [rx]}
nodes:
  p: {type: pose, rest: true}
output: p
