# expect: not-a-mapping 3:1
# the document is a list
- graphrt: 1
- nodes: {}
