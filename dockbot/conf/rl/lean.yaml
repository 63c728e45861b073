# dockbot's sample-lean preset: the default preset's rules and percept with fewer robots and replay, so it
# needs a fifth of the experience for 90% (see docs, "Results and baselines"); all rules stay local:
# - 16 robots learn at once;
# - each step, the robots' transitions go into a memory of the last 200 000 (poses, the unit chosen and its
#   firing probability, the reward), and one batch of 512 of them is learnt from again by the same rules,
#   each TD error weighted by the chosen unit's firing probability now over then, capped at 1
#   (dockbot/phases/rl_replay.py); replay begins after 20 000 transitions, since replaying an early memory
#   of little but crashes made some seeds shun the table for good before any robot had docked;
# - exploration starts less random and ends greedier: the inverse temperature rises from 3 (not 2) to 12
#   (not 8) over the first 500k env steps, whatever the budget. From 4 it shunned the table for good on 2
#   of 20 seeds (no robot had docked before the avoidance set in); from 3, on none; the faster rise to 12
#   gives back the speed a start at 3 costs. Over 500k rather than 1M env steps: greedy success at 200k
#   env steps 94.5-97.3% on training seeds 0-3, against 92.2% and 92.9% (seeds 0, 1) over 1M;
# - near starts twice as long as the default's (over the first 200k env steps, not 100k): greedy success at
#   200k env steps on training seeds 20-39, validation starts, at least 90.5% (mean 94.5%), against 89.5%
#   (mean 93.9%) over 100k and 85.4% (mean 93.2%) with a share of 0.2 over 100k.
# Chosen on starts of another seed than the reported ones (phase.eval.seed=777; training seeds 0-3),
# with the paper's gamma 0.9, which it keeps (the default's 0.95 came later).
defaults:
  - default
  - _self_

name: lean
learner:
  num_robots: 16
  gamma: 0.9
  critic_rate: 0.015
  motor_rate: 0.015
  inverse_temperature: 3.0
  final_inverse_temperature: 12.0
  anneal_env_steps: 500000
  rate_robots: 16
  replay_capacity: 200000
  replay_batch: 512
  replay_updates: 1
  replay_start: 20000
  near_start_env_steps: 200000
budget:
  env_steps: 1000000
  trials: null
