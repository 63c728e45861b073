# python deploy.py [robot=sim] [checkpoint=PATH] [episodes=N | starts=FILE.csv] [greedy=false]
defaults:
  - robot: sim
  - _self_

checkpoint: null   # an rl checkpoint file or run folder; null: the newest rl run under outputs/
episodes: 100      # seeded random starts (ignored when starts is given)
seed: 0
starts: null       # CSV with columns x,y,phi (phi in radians; extra columns ignored)
greedy: true       # false: draw motor units from Eq. 3
top_views: 3       # Fig. 7-style PNGs of the first episodes
torch_threads: null
runs_root: outputs  # where the newest rl run is looked for

hydra:
  run:
    dir: outputs/deploy/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
