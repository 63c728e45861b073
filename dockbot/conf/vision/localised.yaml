# The default preset with an explaining-away wake code and the crops' colour cast removed: 77% of the
# fields localised (target 70%, default preset 62%), but a where phase trained on it finds more oranges
# and misplaces more of them (README, "Vision results").
defaults:
  - default
  - _self_
name: localised
preprocess:
  center: channels
network:
  wake_relaxation_steps: 3
training:
  steps: 36000     # the budget its figures were measured with (the default preset now trains 24 000)
