# expect: unsupported-version 3:10
# format version 2
graphrt: 2
nodes: {}
