# The where phase on plain photo crops only, as before dockbot.data.scenes: no dead leaves, no camera frames,
# no flips or colour shuffles, no hard negatives, no lighting changes (the ablation of README, "The eye in
# unseen scenes"). Everything else is the default preset's.
defaults:
  - default
  - _self_

name: plain
scenes:
  leaves_share: 0.0
  camera_share: 0.0
  photo_scales: [1.0]
  flip: false
  colour_shuffle: 0.0
  negatives_share: 0.0
  gain: [1.0, 1.0]
  gradient: 0.0
  noise: 0.0
