# dockbot's default where preset (see README, "Where results"); where=paper is Section 2.2 as written.
name: default
orange:                      # the simulated orange; each [low, high] is drawn uniformly per image
  radius: [1.4, 2.6]         # px of the 24x16 input
  hue_deg: [18.0, 36.0]      # HSV hue: 0 red, 30 orange, 60 yellow
  saturation: [0.75, 1.0]
  value: [0.65, 1.0]         # brightness of the lit side
  highlight: [0.0, 0.6]      # specular spot (0: matte)
  light_deg: [0.0, 360.0]    # direction of the light in the image plane
  shading: 0.5               # how much darker the side away from the light is (0: flat disc)
  absent_share: 0.2          # share of training images without an orange (target: all-zero where code)
scenes:                      # what the eye trains on besides plain crops (dockbot/data/scenes.py); shares per image
  leaves_share: 0.25         # dead-leaves scenes coloured with the training photos' pixels
  camera_share: 0.25         # simulated camera frames at random poses, textured with the training photos
  photo_scales: [0.5, 1.0, 2.0]  # photo crops come from the photos rescaled by these factors
  flip: true                 # random left-right and up-down flips of photo crops and leaves
  colour_shuffle: 0.5        # share of photo crops and leaves with permuted, jittered colour channels
  negatives_share: 0.5       # share of images with hard negatives: orange bars and blobs, red/yellow discs, ...
  gain: [0.6, 1.3]           # lighting gain per image
  gradient: 0.4              # lighting gradient across an image, up to this much
  noise: 0.04                # sensor noise std, drawn per image from [0, noise]
  max_tilt: 0.5              # camera frames: perspective drawn from [0, max_tilt]
network:
  blocks: [what_to_where, where_to_where]  # also possible: where_to_what, what_to_what
  transfer: relu             # relu | clip (within [0, 1]) | linear
  where_sigma: 1.0           # px: width of the Gaussian target p^L
  relax_steps: 3             # relaxation at performance time: u clamped, p from zero (as trained)
  what_input: deep           # deep: the hierarchy's top read-out (below) | drive: W^bu I | onoff | code: u (the paper)
  init_scale: 0.01           # small random initial weights (a freely relaxing area needs them to learn)
hierarchy:                   # what_input deep: convolutional what layers, each learning by a local rule
  rule: local                # local: each layer's own read-out error | dfa: the top error, fixed random feedback | backprop (not local)
  feedback: readout          # local: a layer's error reaches it through its own read-out weights | random (fixed)
  channels: [16, 16, 16, 16] # units per place of each 3x3 layer; the length is the depth
  kernel: 3
  readout_kernel: 3          # side of each layer's read-out: 3 also reads the neighbours' units (1: a place's own)
  position: true             # the first layer also reads each place's row and column (the border is not the middle)
  steps: 3000                # training steps of the hierarchy, before the associator's (where.training.steps)
  rate: 0.002                # per-synapse normalised rate, annealed on a cosine
  final_rate_share: 0.05
readout:
  window: 2                  # fit the peak on the 5x5 units around the strongest one
  threshold: null            # strength below which there is no orange (null: chosen on validation scenes)
  calibration_crops: 2000
training:
  steps: 5000               # the associator's (after where.hierarchy.steps)
  batch_size: 100
  rate: 1.0
  final_rate_share: 0.05     # cosine annealing of the rate to this share
  relax_steps: 3             # relaxation before the weight update ("a couple of steps")
  start: what                # what: relax from (u, 0), as at performance | target: from A_orig = (u, p^L), the paper
  normalise_rate: true       # divide the rate by the batch's mean squared norm of A_attrac
  validation_crops: 500
  pool_scenes: 100000        # batches come from this many scenes, drawn once by every core (null: fresh scenes)
