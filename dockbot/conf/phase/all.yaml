# The main job (python train.py): vision -> where -> rl -> the whole network in the closed loop. One run
# folder with a sub-folder per phase, each a complete run (config, TensorBoard events, checkpoints,
# figures), then loop/ and summary.json. Each phase's settings are its own phase config, e.g.
# phase.rl.eval.episodes=300; the presets are the usual groups (vision=, where=, rl=).
defaults:
  - vision@vision
  - where@where
  - rl@rl
  - /camera@loop.camera: default
  - _self_

name: all
rl_beside: true                 # with cores for both, rl trains in its own process beside where's training
where:
  hierarchy_threads: 2           # the deep eye's hierarchy learns on both cores; then rl starts beside the associator
loop:                            # as deploy.py perception=vision (conf/deploy.yaml says what each key does)
  episodes: ${phase.rl.eval.episodes}  # the rl evaluation's starts, so the shortcut's success is the baseline
  seed: ${phase.rl.eval.seed}
  where_code: decoded
  track_steps: 5
  keep_blind_steps: 0
  search_steps: 2
  docked_by: perception          # the robot says when it has docked, as on a real robot (a false dock fails)
  dock_margin: auto
  calibration_frames: 2000
  calibration_degree: 2
  calibration_seed: 1
  calibration_scene: validation  # the read-out is calibrated in a scene of the eye's validation photo
  texture_contrasts: [0.5, 1.0]  # one loop per test photo (as table and floor) and contrast: the unseen scenes
  distractors: 8                 # and a scene with this many orange-coloured objects and red / yellow discs
  distractor_contrasts: [1.0]    # around the target (camera.distractors), at each of these contrasts
  top_views: 3
  batch_episodes: 100
  paths: true
  videos: 3                      # movies of the first episodes (loop/movies/); 0: none
  video_fps: 4
  parallel: true                 # with cores to spare, the scenes run at once, each in its own process
