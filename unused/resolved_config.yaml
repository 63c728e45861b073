phase:
  name: rl
  log_every_env_steps: 1000
  figure_every_env_steps: 2000
  checkpoint_every_env_steps: 2000
  eval:
    episodes: 20
    seed: 12345
    top_views: 1
world:
  field_width: 24
  field_height: 16
  speed: 0.9
  turn_rate: 0.1
  dt: 1.0
  shoulder_half_width: 4.0
  dock_max_abs_phi_deg: 0.5
  dock_max_fwd: 1.5
  dock_max_abs_lat: 1.0
  reward_docked: 1.0
  reward_hit: -0.3
  reward_lost: -0.3
  max_steps: 300
  start_phi_min_deg: 0.0
  start_phi_max_deg: 0.0
rl:
  name: default
  learner:
    num_robots: 8
    gamma: 0.95
    critic_rate: 0.04
    motor_rate: 0.04
    trace_decay: 0.0
    actor_rule: advantage
    inverse_temperature: 2.0
    final_inverse_temperature: 8.0
    where_offset_px: 0.2
    replay_capacity: 0
    replay_batch: 256
    replay_updates: 1
    replay_start: 0
  percept:
    where_sigma: 1.0
    heading_cells: 21
    heading_min_deg: -57.29578
    heading_max_deg: 57.29578
    heading_sigma_deg: 5.729578
  budget:
    env_steps: 4000
    trials: null
vision:
  name: default
  data:
    images_dir: null
    short_side: 128
    crop_rows: 16
    crop_cols: 24
    holdout: null
    validation: null
    eval_crops: 2000
    eval_seed: 54321
  preprocess:
    center: crop
    whiten: zca
    zca_epsilon: 0.01
    contrast: global
    fit_crops: 20000
  network:
    sheet_rows: 16
    sheet_cols: 16
    transfer: hard_threshold
    threshold: 0.1
    code_active_share: 0.04
    code_amplitude: 0.2
    topographic_sigma: 0.0
    sleep_noise: 3.0
    td_column_norm: 1.0
    wake_relaxation_steps: 0
    wake_relaxation_rate: 1.0
  training:
    steps: 24000
    batch_size: 100
    wake_rate: 15.0
    sleep_rate: 8.0
    final_rate_share: 0.05
    threshold_rate: 0.01
    pool_crops: 60000
where:
  name: default
  orange:
    radius:
    - 1.4
    - 2.6
    hue_deg:
    - 18.0
    - 36.0
    saturation:
    - 0.75
    - 1.0
    value:
    - 0.65
    - 1.0
    highlight:
    - 0.0
    - 0.6
    light_deg:
    - 0.0
    - 360.0
    shading: 0.5
    absent_share: 0.2
  scenes:
    leaves_share: 0.25
    camera_share: 0.25
    photo_scales:
    - 0.5
    - 1.0
    - 2.0
    flip: true
    colour_shuffle: 0.5
    negatives_share: 0.5
    gain:
    - 0.6
    - 1.3
    gradient: 0.4
    noise: 0.04
    max_tilt: 0.5
  network:
    blocks:
    - what_to_where
    - where_to_where
    transfer: relu
    where_sigma: 1.0
    relax_steps: 3
    what_input: deep
    init_scale: 0.01
  hierarchy:
    rule: local
    feedback: readout
    channels:
    - 16
    - 16
    - 16
    - 16
    kernel: 3
    readout_kernel: 3
    position: true
    steps: 3000
    rate: 0.002
    final_rate_share: 0.05
  readout:
    window: 2
    threshold: null
    calibration_crops: 2000
  training:
    steps: 5000
    batch_size: 100
    rate: 1.0
    final_rate_share: 0.05
    relax_steps: 3
    start: what
    normalise_rate: true
    validation_crops: 500
    pool_scenes: 100000
seed: 0
torch_threads: null
matmul_precision: auto
resume: null
vision_checkpoint: null
runs_root: outputs
