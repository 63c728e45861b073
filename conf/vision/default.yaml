# dockbot's default vision preset (see README, "Vision results").
name: default
data:
  images_dir: null     # null: the photos bundled with scikit-image and scikit-learn; or a folder of png/jpg
  short_side: 96       # rescale each photo so its shorter side has this many pixels (null: as is)
  crop_rows: 16
  crop_cols: 24
  holdout: null        # photo file names held out for evaluation (null: the last photo listed)
  eval_crops: 2000
  eval_seed: 54321
preprocess:
  center: crop         # crop: subtract each image's mean over pixels and channels | none
  whiten: zca          # zca | none
  zca_epsilon: 0.01    # ZCA regulariser, as a share of the largest eigenvalue (larger: more low-pass)
  contrast: global     # global: one fitted scale | crop: each image to unit norm | none
  fit_crops: 20000
network:
  sheet_rows: 16
  sheet_cols: 16
  transfer: shifted_relu
  threshold: 0.02
  winners: 10
  code_active_share: 0.05
  code_amplitude: 0.2
  topographic_sigma: 0.0
  sleep_noise: 0.5
  td_column_norm: 1.0
training:
  steps: 20000
  batch_size: 100
  wake_rate: 0.5
  sleep_rate: 0.5
  threshold_rate: 0.0
