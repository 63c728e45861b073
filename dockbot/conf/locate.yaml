# python -m dockbot.locate checkpoint=PATH source=FOLDER|GLOB|IMAGE|VIDEO|BAG
checkpoint: null   # a where checkpoint file or run folder; null: the newest where run under runs_root
source: ???        # a folder of images, a glob pattern (quote it), one image, a video file, or a rosbag2
                   # bag (an .mcap file or its folder; extra [bags])
image_topic: null  # a bag's camera topic (Image or CompressedImage); null: its only one
batch_size: 256    # images run through the eye at once
torch_threads: null
matmul_precision: auto  # auto: bf16 products where the CPU has them natively, else ieee (see train.yaml)
runs_root: outputs

hydra:
  run:
    dir: outputs/locate/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
