# dockbot's default vision preset (see README, "Vision results"); vision=localised is the variant that localises.
name: default
data:
  images_dir: null     # null: the photos bundled with scikit-image and scikit-learn; or a folder of png/jpg
  short_side: 128      # rescale each photo so its shorter side has this many pixels (null: as is)
  crop_rows: 16
  crop_cols: 24
  holdout: null        # test photos: held out of everything, for evaluation (null: the last photo listed)
  validation: null     # photos that choose the eye's decisions, trained on by no phase (null: the last of the rest)
  eval_crops: 2000
  eval_seed: 54321
preprocess:
  center: crop         # crop: subtract each image's mean over pixels and channels | channels: each channel's own | none
  whiten: zca          # zca | none
  zca_epsilon: 0.01    # ZCA regulariser, as a share of the largest eigenvalue (larger: more low-pass)
  contrast: global     # global: one fitted scale | crop: each image to unit norm | none
  fit_crops: 20000
network:
  sheet_rows: 16
  sheet_cols: 16
  transfer: hard_threshold  # u = h where h > threshold, else 0 | shifted_relu: max(0, h - threshold)
  threshold: 0.1            # initial per-unit threshold (homeostasis moves it)
  code_active_share: 0.04   # sleep code: each unit fires with this probability (and the homeostatic target)
  code_amplitude: 0.2       # mean of the sleep code's exponential amplitudes (imagined images have norm ~1)
  topographic_sigma: 0.0    # > 0: the sleep code spreads over neighbours on the sheet (topographic map)
  sleep_noise: 3.0          # pixel noise of imagined images, relative to a unit-norm image's pixel
  td_column_norm: 1.0       # each unit's generative weights keep this norm (null: free)
  wake_relaxation_steps: 0  # wake code: steps of u <- g(u + rate * W^bu (I - W^td u)) that explain the image away
                            # (0: the feed-forward code g(W^bu I), the one recognition always uses)
  wake_relaxation_rate: 1.0 # the rate of those steps, in (0, 1]
training:
  steps: 24000        # chosen on the validation photo: as good there as 36 000 (docs: Vision, Results)
  batch_size: 100
  wake_rate: 15.0
  sleep_rate: 8.0
  final_rate_share: 0.05
  threshold_rate: 0.01
  pool_crops: 60000   # batches are drawn from this many crops, preprocessed once (null: fresh crops)
