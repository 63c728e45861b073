# The paper's algorithm (Section 2.3.2, steps 1-10) exactly: one robot, TD(0) critic, the active motor
# unit alone learns (dW^m_i = rate * delta * m_i * f), P(m_i) = softmax(2 a). The paper gives no rates.
name: paper
learner:
  num_robots: 1
  gamma: 0.9
  critic_rate: 0.1
  motor_rate: 0.1
  trace_decay: 0.0
  actor_rule: active
  inverse_temperature: 2.0
  final_inverse_temperature: null
  anneal_env_steps: null
  rate_robots: null         # the paper has one robot; more (num_robots) add up their changes at these rates
  window_tolerance: 1.0e-12 # the paper's products: the window leaves out only entries of f that are exactly 0
                            # (the codes zero their tails below 1e-12), in one compiled kernel a step; null: the
                            # same products as tensor operations
  near_start_share: 0.0     # the paper: every trial starts from the uniform start distribution
  near_start_env_steps: 100000
  where_offset_px: 0.0      # the paper: the exact position (its shortcut)
  replay_capacity: 0        # transitions remembered for replay (dockbot/phases/rl_replay.py); 0: none
  replay_batch: 256          # transitions a replay learns from
  replay_updates: 1          # replays after each step
  replay_start: 0            # replay begins once the memory holds this many transitions
percept:
  where_sigma: 1.0          # px
  heading_cells: 7          # Phi: seven Gaussians with centres -45 ... 45 deg
  heading_min_deg: -45.0
  heading_max_deg: 45.0
  heading_sigma_deg: 15.0   # the paper gives none; one cell spacing
budget:
  trials: 20000
  env_steps: null
