# expect: empty-document 0:0
# only comments: no document
