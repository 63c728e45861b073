# The docking world of Section 2.3.1; units are pixels of the 24x16 visual field.
field_width: 24            # columns of the visual field (|lat| < 12 is in view)
field_height: 16           # rows (0 <= fwd < 16; fwd = 0 is the gripper tips)
speed: 0.9                 # motor units 1/2: v = +0.9 / -0.9 per step (Eq. 1)
turn_rate: 0.1             # motor units 3/4: phi_dot = +0.1 / -0.1 rad per step
dt: 1.0
shoulder_half_width: 4.0   # wh: hit when x < |sin phi| * wh, or x < 0
dock_max_abs_phi_deg: 0.5  # docked when |phi| < 0.5 deg and fwd < 1.5 and |lat| < 1
dock_max_fwd: 1.5
dock_max_abs_lat: 1.0
reward_docked: 1.0
reward_hit: -0.3
reward_lost: -0.3
max_steps: 300             # a trial ends as timeout after this many steps (R = 0)
start_phi_min_deg: 0.0     # starts: heading drawn uniformly in [min, max]; the paper starts at 0
start_phi_max_deg: 0.0
