# Not local, never the default: the deep eye's hierarchy trained by backpropagation of the top read-out's
# error, for users who put accuracy before locality (and the reference that shows what locality costs).
defaults:
  - default
  - _self_

name: backprop
hierarchy:
  rule: backprop
