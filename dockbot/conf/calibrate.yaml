# python -m dockbot.calibrate checkpoint=PATH source=FOLDER|GLOB|VIDEO|BAG truth=truth.csv
checkpoint: null     # a where checkpoint file or run folder; null: the newest where run under runs_root
source: ???          # the frames taken where the orange's place was measured: as python -m dockbot.locate reads
truth: ???           # a CSV: name, fwd_m, lat_m (the orange ahead of the gripper tips, and to the robot's left, m)
image_topic: null    # a bag's camera topic (Image or CompressedImage); null: its only one
crop:                # shares of each frame cut off before the eye sees it: the robot's robot.crop
  top: 0.0
  bottom: 0.0
  left: 0.0
  right: 0.0
field_width_m: 0.24  # the visual field's width on the floor (after crop), in metres: robot.drive.field_width_m
degree: 2            # polynomial degree of the map (as deploy.py's calibration_degree)
holdout_share: 0.2   # the share of frames the reported error is measured on, left out of that fit (0: none)
seed: 0              # which frames are held out
batch_size: 256      # images run through the eye at once
torch_threads: null
matmul_precision: auto  # auto: bf16 products where the CPU has them natively, else ieee (see train.yaml)
runs_root: outputs

hydra:
  run:
    dir: outputs/calibrate/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
