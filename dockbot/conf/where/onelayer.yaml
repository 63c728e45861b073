# The paper's one-layer eye with dockbot's training: the associator reads the what drive W^bu I of the
# vision phase directly (no hierarchy). Everything else is the default preset's.
defaults:
  - default
  - _self_

name: onelayer
network:
  what_input: drive
training:              # the budget the one-layer eye was measured with
  steps: 10000
  pool_scenes: 200000
