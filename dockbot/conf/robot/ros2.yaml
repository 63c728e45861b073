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
max_run_s: 120.0                          # then a zero command and the run ends (outcome timeout)
track_steps: 5                            # the eye lost the orange: decide on where the commanded moves put
                                          # the last sighting, up to this many decisions, then stop; 0: stop
crop:                                     # shares of the camera frame cut off before the 24x16 input
  top: 0.0
  bottom: 0.0
  left: 0.0
  right: 0.0
drive:                                    # one command period of a unit moves the robot one world step
  linear_speed: 0.05                      # m/s of 'forward' / 'backward'
  angular_speed: 0.25                     # rad/s of 'left' / 'right'
  max_linear: 0.1                         # limits no command passes
  max_angular: 0.5
