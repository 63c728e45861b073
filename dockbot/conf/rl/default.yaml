# dockbot's default preset: the paper's rule on the same kind of f, with seven changes that are all
# still local (see README, "Results"):
# - 256 robots learn at once (their weight changes add up, each robot applying the paper's rule);
# - the 'advantage' actor rule: every motor unit learns delta * (m_i - P(m_i)) * f, not just the active one;
# - a finer, wider heading code: one cell per 0.1 rad turn step over +-1 rad (the paper's 7 cells over
#   +-45 deg alias nearby headings, and greedy robots that turned past 45 deg swung until timeout);
# - exploration annealed: the inverse temperature beta of Eq. 3 rises from 2 to 8 over the first 2M env
#   steps, whatever the budget (a shorter budget stops on the same learning curve, not greedier sooner);
# - near starts at first: a tenth of the trials starts a few forward moves short of the docking window,
#   falling to none over the first 100k env steps, so the first docks need no luck (without them, 5 of 40
#   training seeds 20-59 had shunned the table for good by 300k env steps; with them none);
# - the shortcut's Gaussian is moved by a per-trial offset (std 0.2 px), so the motor units also work
#   with a real eye, whose reading is a little off (README, "The eye in the loop");
# - a longer horizon: gamma 0.95, not the paper's 0.9. A start is about 25 steps from docking, where
#   0.9^25 = 0.07 leaves the far field almost flat; with 0.95 the preset needs a third of the experience
#   (2M env steps, not 6M). Chosen on the validation starts (phase.eval.seed=777, training seeds 0-7).
name: default
learner:
  num_robots: 256
  gamma: 0.95
  critic_rate: 0.04
  motor_rate: 0.04
  trace_decay: 0.0
  actor_rule: advantage
  inverse_temperature: 2.0
  final_inverse_temperature: 8.0
  anneal_env_steps: 2000000  # beta reaches its final value after this many env steps (every robot's moves)
  rate_robots: 256           # the most robots whose changes add up at the full rates: with more, a step's
                             # summed change is scaled by rate_robots / num_robots (raise num_robots alone)
  window_tolerance: 0.01     # read and learn on the window of f above 1% of its peak (7 cells an axis: 343
                             # of 8064 entries, dockbot/networks/windowed.py); null: the dense products
  near_start_share: 0.1      # share of trials started a few forward moves short of docking, at first
  near_start_env_steps: 100000  # ... falling linearly to none over this many env steps
  where_offset_px: 0.2  # std (px) of a per-trial offset of the perceived orange: motor units an eye can drive
  replay_capacity: 0        # transitions remembered for replay (dockbot/phases/rl_replay.py); 0: none
  replay_batch: 256          # transitions a replay learns from
  replay_updates: 1          # replays after each step
  replay_start: 0            # replay begins once the memory holds this many transitions
percept:
  where_sigma: 1.0
  heading_cells: 21
  heading_min_deg: -57.29578   # -1 rad
  heading_max_deg: 57.29578
  heading_sigma_deg: 5.729578  # 0.1 rad: one turn step
budget:
  env_steps: 2000000
  trials: null
