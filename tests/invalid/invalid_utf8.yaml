# expect: invalid-utf8 3:17
# a Latin-1 byte in a UTF-8 file
description: café au lait
graphrt: 1
