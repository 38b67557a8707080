# Dav's body as data (thesis 2.2, Table 2.1, Fig. 2.2, Tables 2.2-2.4). Metres and radians.
# D-H rows are standard: A = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha) (eq. 2.9 as corrected).
# Where the thesis gives no figure, the value is an assumption, said so on its line.

joints:    # name: [group, lower limit, upper limit]; the limits are assumed (no table gives them)
  base_steer_1: [base, -3.1416, 3.1416]
  base_roll_1:  [base, -1.0e9, 1.0e9]
  base_steer_2: [base, -3.1416, 3.1416]
  base_roll_2:  [base, -1.0e9, 1.0e9]
  base_steer_3: [base, -3.1416, 3.1416]
  base_roll_3:  [base, -1.0e9, 1.0e9]
  base_steer_4: [base, -3.1416, 3.1416]
  base_roll_4:  [base, -1.0e9, 1.0e9]
  torso_roll:   [torso, -1.5708, 1.5708]
  torso_pitch:  [torso, -0.5236, 1.5708]
  neck_roll:    [neck, -1.5708, 1.5708]
  neck_pitch:   [neck, -0.7854, 0.7854]
  neck_yaw:     [neck, -0.7854, 0.7854]
  eye_tilt:     [head, -0.5236, 0.5236]     # coupled: both eyes tilt together (2.2.3)
  eye_pan_left: [head, -0.7854, 0.7854]
  eye_pan_right: [head, -0.7854, 0.7854]
  mouth:        [head, 0.0, 0.5236]
  brows:        [head, -0.3491, 0.3491]
  left_arm_1:   [left_arm, -3.1416, 3.1416]
  left_arm_2:   [left_arm, -1.5708, 1.5708]
  left_arm_3:   [left_arm, -3.1416, 3.1416]
  left_arm_4:   [left_arm, -2.3562, 0.0]
  left_arm_5:   [left_arm, -3.1416, 3.1416]
  left_arm_6:   [left_arm, -1.5708, 1.5708]
  left_arm_7:   [left_arm, -3.1416, 3.1416]
  right_arm_1:  [right_arm, -3.1416, 3.1416]
  right_arm_2:  [right_arm, -1.5708, 1.5708]
  right_arm_3:  [right_arm, -3.1416, 3.1416]
  right_arm_4:  [right_arm, -2.3562, 0.0]
  right_arm_5:  [right_arm, -3.1416, 3.1416]
  right_arm_6:  [right_arm, -1.5708, 1.5708]
  right_arm_7:  [right_arm, -3.1416, 3.1416]
  # The hands: Table 2.1 counts 43 DOF in all, of which 8 + 2 + 3 + 5 + 2 x 7 = 32 are named,
  # which leaves 11 for two hands: an odd number that two alike cannot share, and no hand
  # figure is given. We assume five fingers of one flexion joint each per hand (42 in all).
  left_thumb:   [left_hand, 0.0, 1.5708]
  left_index:   [left_hand, 0.0, 1.5708]
  left_middle:  [left_hand, 0.0, 1.5708]
  left_ring:    [left_hand, 0.0, 1.5708]
  left_little:  [left_hand, 0.0, 1.5708]
  right_thumb:  [right_hand, 0.0, 1.5708]
  right_index:  [right_hand, 0.0, 1.5708]
  right_middle: [right_hand, 0.0, 1.5708]
  right_ring:   [right_hand, 0.0, 1.5708]
  right_little: [right_hand, 0.0, 1.5708]

# [joint, a, alpha (deg), d]; a and d given in mm in the thesis, here in m.
dh:
  torso_left:                           # Table 2.2 (a): to the left arm's mount
    - [torso_roll, 0.0, 90, 0.0]
    - [torso_pitch, 0.320, 180, -0.155]
  torso_right:                          # Table 2.2 (b): to the right arm's mount
    - [torso_roll, 0.0, 90, 0.0]
    - [torso_pitch, 0.320, 180, 0.155]
  torso_neck:                           # Table 2.2 (c): to the neck's mount
    - [torso_roll, 0.0, 90, 0.0]
    - [torso_pitch, 0.283, 180, 0.0]
  neck:                                 # Table 2.3, links 1-4: to the left eye
    - [neck_roll, 0.0, 90, 0.0]
    - [neck_pitch, 0.032, -90, 0.0]
    - [neck_yaw, 0.101, 90, 0.077]
    - [eye_tilt, 0.0, 0, -0.053]
  neck_right:                           # Table 2.3, links 1-3 and 4': to the right eye
    - [neck_roll, 0.0, 90, 0.0]
    - [neck_pitch, 0.032, -90, 0.0]
    - [neck_yaw, 0.101, 90, 0.077]
    - [eye_tilt, 0.0, 0, 0.053]
  arm:                                  # Table 2.4: the 7-DOF arm in its own base frame
    - [arm_1, 0.0, -90, 0.0]
    - [arm_2, 0.0, 90, 0.0]
    - [arm_3, 0.0, -90, 0.3099]
    - [arm_4, 0.060, 0, 0.4999]
    - [arm_5, 0.030, -90, 0.0]
    - [arm_6, 0.0, 90, 0.0]
    - [arm_7, 0.0, -90, 0.080]

# The whole body: the torso's frame 0 sits on the base, its z axis up (assumed 0.60 m above the
# floor: the thesis gives the base's footprint and the robot's 1.7 m, not the base's height);
# each arm's and the neck's frame 0 is the torso end frame that mounts it (Fig. 2.7).
torso_height: 0.60
whole_body:
  left_hand: [torso_left, arm, "left_"]     # the arm's joints named left_arm_1 ...
  right_hand: [torso_right, arm, "right_"]
  left_camera: [torso_neck, neck]
  right_camera: [torso_neck, neck_right]

# Inertial parameters per D-H link (the thesis gives none): [mass kg, centre of mass in the
# link's own frame i (m), principal moments about it (kg m^2)]. Each link is taken as a solid
# cylinder of aluminium along its D-H offset, sized from the CAD drawings (Figs. 2.6-2.11), so
# that torso, neck, head and arms weigh about 40 kg of Dav's 242 (the rest: base, batteries).
inertia:
  torso_left:
    - [8.0, [0.0, 0.0, 0.0], [0.20, 0.20, 0.12]]
    - [12.0, [-0.16, 0.0, 0.08], [0.10, 0.30, 0.30]]
  torso_right:
    - [8.0, [0.0, 0.0, 0.0], [0.20, 0.20, 0.12]]
    - [12.0, [-0.16, 0.0, -0.08], [0.10, 0.30, 0.30]]
  torso_neck:
    - [8.0, [0.0, 0.0, 0.0], [0.20, 0.20, 0.12]]
    - [12.0, [-0.14, 0.0, 0.0], [0.10, 0.28, 0.28]]
  neck:
    - [0.8, [0.0, 0.0, 0.0], [0.002, 0.002, 0.001]]
    - [0.6, [-0.016, 0.0, 0.0], [0.001, 0.001, 0.001]]
    - [2.5, [-0.05, 0.0, -0.03], [0.012, 0.015, 0.012]]
    - [0.2, [0.0, 0.0, 0.01], [0.0001, 0.0001, 0.0001]]
  neck_right:
    - [0.8, [0.0, 0.0, 0.0], [0.002, 0.002, 0.001]]
    - [0.6, [-0.016, 0.0, 0.0], [0.001, 0.001, 0.001]]
    - [2.5, [-0.05, 0.0, -0.03], [0.012, 0.015, 0.012]]
    - [0.2, [0.0, 0.0, -0.01], [0.0001, 0.0001, 0.0001]]
  arm:
    - [1.2, [0.0, 0.0, 0.0], [0.002, 0.002, 0.002]]
    - [1.0, [0.0, 0.0, 0.0], [0.002, 0.002, 0.002]]
    - [3.0, [0.0, 0.15, 0.0], [0.025, 0.004, 0.025]]
    - [2.2, [-0.03, 0.0, -0.24], [0.045, 0.045, 0.003]]
    - [0.8, [-0.015, 0.0, 0.0], [0.001, 0.001, 0.001]]
    - [0.6, [0.0, 0.0, 0.0], [0.001, 0.001, 0.001]]
    - [0.5, [0.0, 0.0, -0.04], [0.0008, 0.0008, 0.0004]]

# The arm's DC motors (thesis 2.4.1; no figures given): a 40 mm graphite-brush motor of the
# period (torque and back-EMF constants 0.0302, 0.299 ohm, 0.082 mH, rotor and gear inertia
# 1.42e-5 kg m^2) behind reductions of 1/160 (shoulder), 1/100 (elbow), 1/50 (wrist).
# [ka N m/A, kb V s/rad, R ohm, L H, Jm kg m^2, Bm N m s/rad, n = theta_L / theta_m]
motors:
  arm:
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.00625]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.00625]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.00625]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.01]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.02]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.02]
    - [0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.02]
