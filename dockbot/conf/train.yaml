# python train.py [phase=all|vision|where|rl] [rl=default|paper] [vision=default] [where=default] [world=paper] [key=value ...]
defaults:
  - phase: all      # the main job: vision -> where -> rl -> the closed loop
  - world: paper
  - rl: default
  - vision: default
  - where: default
  - optional hparams_search: null  # rl_optuna: an Optuna study of the rl preset
  - _self_
  - optional launcher: null        # local_pool (joblib) or slurm (submitit): how -m sweeps run their jobs (after
                                   # _self_: launcher=slurm sets resume=auto)

seed: 0
# torch CPU threads for this job (null: one, or the job's share of the cores under launcher=local_pool
# or launcher=slurm; one is fastest on a shared machine, see bench/contention.py). The run's resolved
# config records the count used.
torch_threads: null
# float32 matrix products: auto (bf16 where the CPU multiplies bfloat16 natively, AMX or AVX512-BF16,
# 3-4x faster; else ieee) | ieee (exact float32) | bf16. The resolved config records the one used.
matmul_precision: auto
# a checkpoint file or run folder to continue from (its config is used, so it ends where it would have);
# auto: this run's own folder, if an earlier start of it left a checkpoint there (a requeued cluster job).
resume: null
# phase where: the vision checkpoint (file or run folder) to start from; null: the newest vision run under runs_root.
vision_checkpoint: null
runs_root: outputs

hydra:
  run:
    dir: outputs/${phase.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
