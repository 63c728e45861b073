# A real robot through ROS 2 (dockbot/robots/ros2.py; needs the extra: pip install -e '.[ros2]').
name: ros2
node_name: dockbot
camera_topic: /camera/image_raw
camera_type: sensor_msgs/msg/Image        # or sensor_msgs/msg/CompressedImage (JPEG/PNG)
odom_topic: /odom                         # nav_msgs/msg/Odometry: phi = yaw - yaw at start, unwrapped
command_topic: /cmd_vel
command_type: geometry_msgs/msg/Twist     # or geometry_msgs/msg/TwistStamped
gripper_topic: /gripper/close             # on docking, once; null: no gripper command
gripper_type: std_msgs/msg/Bool
gripper_value: true
rate_hz: 10.0                             # commands a second (rosaria stops after 600 ms without one)
sensor_timeout_s: 0.5                     # zero command while the camera or the odometry is silent longer
use_stamps: true                          # when a frame or odometry was taken: its header stamp (false: its
                                          # arrival; for a robot whose clock is not this computer's)
max_run_s: 120.0                          # then a zero command and the run ends (outcome timeout)
track_steps: 5                            # the eye lost the orange: decide on where the commanded moves put
                                          # the last sighting, up to this many decisions, then stop; 0: stop
search_steps: 2                           # until the eye has seen the orange, step backward up to this many
                                          # times (the orange at the gripper is below the view); 0: wait
calibration: null                         # a calibration.json (deploy.py robot=sim perception=vision leaves one):
                                          # the eye's read-out mapped to the floor; null: the ideal camera
dock_margin: auto                         # docked only where the read target lies this far (px) inside the
                                          # docking window; auto: robot.calibration's measured margin (else 0)
record: false                             # run.mcap in the run folder: the camera and odometry received, the
                                          # decisions and commands; deploy.py robot=video robot.source=<it> replays it
debug:                                    # what the driver shows while it drives (~/: under the node's name); null: off
  eye_input_topic: ~/eye_input            # sensor_msgs/Image rgb8 24x16: the cropped frame as the eye takes it
  where_topic: ~/where                    # sensor_msgs/Image mono8 24x16: the relaxed where activity (1 = 255)
  percept_topic: ~/percept                # std_msgs/Float32MultiArray: fwd, lat (px), seen, fresh, phi (rad)
  decision_topic: ~/decision              # std_msgs/String, JSON: unit, action, P(m_i), command, why it stopped
  diagnostics_topic: /diagnostics         # diagnostic_msgs/DiagnosticArray at 1 Hz: sensor ages, command rate,
                                          # state (/diagnostics: where ROS's diagnostic tools look)
crop:                                     # shares of the camera frame cut off before the 24x16 input
  top: 0.0
  bottom: 0.0
  left: 0.0
  right: 0.0
drive:                                    # each decision is one move closed on odometry (dockbot/robots/moves.py)
  field_width_m: 0.24                     # the visual field's 24 px on the floor, in metres: a step is 0.9 px of it
  linear_speed: 0.05                      # m/s of 'forward' / 'backward' at most (slower as a move ends)
  angular_speed: 0.25                     # rad/s of 'left' / 'right' at most: a turn is 0.1 rad, to the 0.1 rad grid
  max_linear: 0.1                         # limits no command passes (a speed above its limit is said at start)
  max_angular: 0.5
  heading_tolerance_deg: 0.1              # a turn ends this close to its heading (docking needs |phi| < 0.5 deg)
  distance_tolerance: 0.05                # a step ends this close to its length, as a share of it
  settle_s: 0.1                           # after a move the robot stands this long; decisions on frames taken after
  move_timeout_s: 3.0                     # a move the base has not carried out by then is given up
