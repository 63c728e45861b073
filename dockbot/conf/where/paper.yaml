# The paper's where phase as Section 2.2 states it: the associator reads the sparse what code u, the
# training relaxation starts at A_orig = (u, p^L) for a couple of steps, the rule is the plain
# dW = rate (A_orig - A_attrac) A_attrac^T, and performance relaxes 10 steps (Fig. 5). Everything else
# (the orange, the read-out, the budget) is the default preset's.
defaults:
  - default
  - _self_

name: paper
network:
  what_input: code
  relax_steps: 10
training:
  start: target
  relax_steps: 2
  normalise_rate: false
