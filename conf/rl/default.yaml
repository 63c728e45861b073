# dockbot's default preset: many robots learning at once with the 'advantage' actor rule.
name: default
learner:
  num_robots: 64
  gamma: 0.9
  critic_rate: 0.1
  motor_rate: 0.1
  trace_decay: 0.0
  actor_rule: advantage
  inverse_temperature: 2.0
  final_inverse_temperature: null
percept:
  where_sigma: 1.0
  heading_cells: 7
  heading_min_deg: -45.0
  heading_max_deg: 45.0
  heading_sigma_deg: 15.0
budget:
  env_steps: 1000000
  trials: null
