# The deep eye with direct feedback alignment: the top read-out's error map reaches every layer through a
# fixed random 1x1 map of its own, at the same place of the field. Everything else is the default preset's.
defaults:
  - default
  - _self_

name: dfa
hierarchy:
  rule: dfa
