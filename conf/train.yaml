# python train.py [phase=rl|vision] [rl=default|paper] [vision=default] [world=paper] [key=value ...]
defaults:
  - phase: rl
  - world: paper
  - rl: default
  - vision: default
  - _self_

seed: 0
# torch CPU threads for this job (null: torch's default); set it per job in parallel sweeps.
torch_threads: null
# a checkpoint file or run folder to continue from (its config is used, so it ends where it would have).
resume: null

hydra:
  run:
    dir: outputs/${phase.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
