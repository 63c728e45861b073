# @package _global_
# Optuna (TPE) tunes the rl phase's default preset for the greedy success rate on the evaluation starts,
# the value python train.py returns (extra [sweep]: hydra-optuna-sweeper):
#   python train.py hparams_search=rl_optuna                               # 20 trials, one after another
#   python train.py hparams_search=rl_optuna hydra.sweeper.n_trials=50 rl.budget.env_steps=3000000
#   python train.py hparams_search=rl_optuna launcher=local_pool hydra.sweeper.n_jobs=2   # 2 at once
# The study is in memory unless hydra.sweeper.storage names a database (sqlite:///optuna.db) to resume it.
defaults:
  - override /phase: rl
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

# The study searches eligibility traces too, which span all of f: the dense products, not the window.
rl:
  learner:
    window_tolerance: null

hydra:
  mode: MULTIRUN
  sweeper:
    direction: maximize
    study_name: rl_${rl.name}
    storage: null
    n_trials: 20
    n_jobs: 1
    sampler:
      seed: 1234
    params:
      # rates above ~0.1 diverge with the preset's 256 robots (their changes add up); a trial that
      # diverges anyway returns success 0 and the study goes on (dockbot.tasks.train)
      rl.learner.critic_rate: tag(log, interval(0.005, 0.08))
      rl.learner.motor_rate: tag(log, interval(0.005, 0.08))
      rl.learner.gamma: interval(0.8, 0.98)
      rl.learner.trace_decay: interval(0.0, 0.9)           # lambda of the eligibility traces
      rl.learner.inverse_temperature: interval(1.0, 4.0)   # beta at the start ...
      rl.learner.final_inverse_temperature: interval(4.0, 16.0)  # ... and after anneal_env_steps
  callbacks:
    multirun_config:   # Optuna's sweeper does not save multirun.yaml at the sweep root; this does
      _target_: dockbot.sweeps.SaveMultirunConfig
