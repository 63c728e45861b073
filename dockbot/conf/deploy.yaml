# python deploy.py [robot=sim] [checkpoint=PATH] [episodes=N | starts=FILE.csv] [greedy=false] [perception=vision] [video=true]
defaults:
  - robot: sim
  - camera: default
  - _self_

checkpoint: null   # an rl checkpoint file or run folder; null: the newest rl run under outputs/
episodes: 100      # seeded random starts (ignored when starts is given)
seed: 0
starts: null       # CSV with columns x,y,phi (phi in radians; extra columns ignored)
greedy: true       # false: draw motor units from Eq. 3
top_views: 3       # Fig. 7-style PNGs of the first episodes
batch_episodes: 100   # episodes simulated at a time: memory stays flat in the number of starts
paths: true        # paths.csv: one row per pose of every episode (episode, step, x, y, phi); false: none
torch_threads: null
matmul_precision: auto  # auto: bf16 products where the CPU has them natively, else ieee (see train.yaml)
runs_root: outputs  # where the newest rl (and where) run is looked for
perception: oracle  # oracle: the paper's shortcut (p placed from the pose) | vision: camera -> eye -> p
eye: null           # perception=vision: a where checkpoint (file or run folder); null: the newest where run
where_code: decoded # vision: decoded (unit Gaussian at the eye's read-out) | relaxed (the eye's p, unit peak)
track_steps: 5      # vision: when the eye loses the orange, act on where its own moves put the last sighting
                    # for up to this many decisions (dockbot/runtime/tracking.py), then stop; 0: stop at once
keep_blind_steps: 0 # vision: after that, repeat the last action this many steps, then stop
search_steps: 2     # vision: until the eye has seen the orange, step backward up to this many times (a step is
                    # 0.9 px: an orange at the gripper, below the view, comes into it); 0: stop at once
docked_by: world    # world: the world says when a robot has docked (the paper's trials) | perception (vision):
                    # the robot says so from what it sees, as a real robot's driver does; closing the gripper
                    # where the world disagrees is a false_dock
dock_margin: auto   # docked_by=perception: the perceived target must lie this far (px) inside the docking
                    # window's forward and lateral bounds; auto: the margin the read-out calibration measured
                    # around the window (0 without one); robot.dock_margin is the driver's
calibration_frames: 2000  # vision, decoded: fit the eye's read-out to the floor on this many frames at random
                          # poses of this camera (dockbot/runtime/calibration.py); 0: assume the ideal camera
calibration_degree: 2     # polynomial degree of that map
calibration_seed: 1       # the calibration poses' seed (apart from the episodes' seed)
calibration_scene: validation  # validation: calibrate in a scene textured with the eye's validation photo, so
                          # nothing is fitted in the scene the robot is evaluated in | camera: this camera's scene
video: false        # true: movies/episode_NNNN.mp4: camera image | where activity | top view, per step
video_episodes: null # how many episodes get a movie (the first ones); null: every episode
video_fps: 4

hydra:
  run:
    dir: outputs/deploy/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
