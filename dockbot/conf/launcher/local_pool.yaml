# @package _global_
# Sweep jobs in parallel on this machine (extra [sweep]: hydra-joblib-launcher):
#   python train.py -m launcher=local_pool phase=rl rl.learner.motor_rate=0.02,0.04 seed=0,1,2
# Each job runs torch on cores // n_jobs threads (dockbot.tasks.set_threads), so the jobs share the
# cores instead of oversubscribing them; torch_threads=N overrides that.
defaults:
  - override /hydra/launcher: joblib

hydra:
  launcher:
    n_jobs: -1   # one job per core (joblib's -1); fewer jobs get more threads each
