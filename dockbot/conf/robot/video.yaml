# Real footage through the trained network, nothing moves (dockbot/robots/video.py).
name: video
source: null         # a camera index (0), a video file or a stream URL (OpenCV VideoCapture), or a
                     # rosbag2 bag: an .mcap file or its folder (extra [bags]), frames and odometry
image_topic: null    # a bag's camera topic (Image or CompressedImage); null: its only one
odom_topic: null     # a bag's odometry topic (phi, unless angle_log is given); null: its only one, if any
angle: 0.0           # the heading phi (radians) of every frame when there is no angle_log (nor bag odometry)
angle_log: null      # a CSV with columns time,phi (seconds from the first frame, radians), interpolated
fps: null            # frame rate for the frame times; null: the source's own
max_frames: null     # stop after this many frames (a live camera never ends); null: until the source ends
track_steps: 0       # footage does not follow the decisions' moves, so nothing is tracked
search_steps: 0      # nor does it step back to search
calibration: null    # a calibration.json (deploy.py robot=sim perception=vision leaves one): the eye's
                     # read-out mapped to the floor; null: the ideal camera
dock_margin: auto    # 'docked' only where the read target lies this far (px) inside the docking window;
                     # auto: the calibration's measured margin (else 0)
video: true          # annotated.mp4: frame | where activity, an arrow for the action
crop:                # shares of the frame cut off before it is shrunk to the network's 24x16 input
  top: 0.0
  bottom: 0.0
  left: 0.0
  right: 0.0
drive:               # the commands the decisions would send (decisions.csv)
  linear_speed: 0.05   # m/s of 'forward' / 'backward'
  angular_speed: 0.25  # rad/s of 'left' / 'right'
  max_linear: 0.1
  max_angular: 0.5
