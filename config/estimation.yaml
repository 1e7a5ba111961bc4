# The state estimator (src/estimation/; paper Sec. VII and its ref [49]; the filter of Bloesch et
# al., RSS 2012) and the simulated proprioceptive sensors it reads (src/sim/proprioception.cc).
# What the loop reads (--estimator on run, plan, bench): "truth" the simulator's state, "ekf" the
# estimate from the simulated sensors (docs/estimation.md). truth stays the default until ekf
# meets issue 25's closed-loop bars.
estimator: truth
ekf:
  # IMU white-noise densities: accelerometer m/s²/√Hz, gyroscope rad/s/√Hz. Source: Xsens MTi-1
  # class MEMS (120 µg/√Hz, 0.007 °/s/√Hz) — noisier than a tactical IMU, so a conservative default.
  accel_noise: 1.2e-3
  gyro_noise: 1.2e-4
  # Bias random walks: accelerometer m/s³/√Hz, gyroscope rad/s²/√Hz (ours: lets a turn-on bias be
  # learned in seconds; the MTi-1's in-run instability is 0.03 mg and 10 °/h).
  accel_bias_walk: 1.0e-4
  gyro_bias_walk: 1.0e-5
  # A contact point's random walk, m/√s: in stance (contact deformation, the round foot rolling;
  # Bloesch et al. 2012) and in swing (large: the next touch-down's measurement places it).
  foot_noise_stance: 0.002
  foot_noise_swing: 1.0
  # Leg kinematics' foot position noise, m (ours: HyQ's link lengths known to mm, the foot's
  # contact point on its 2 cm sphere).
  kinematics_noise: 0.005
  # χ² gate on one stance foot's 3-D residual (99.9 %, 3 dof): beyond it the foot is taken as
  # slipping and its measurement rejected; 0 = off.
  chi2_gate: 16.27
  # Initial standard deviations: m, m/s, rad (roll/pitch), rad (yaw), m, m/s², rad/s. The filter
  # starts from the known start pose (the robot standing where the map begins), so its tilt is
  # known to 0.1 degree: with a loose tilt (0.02 rad) the filter took a part of the accelerometer's
  # turn-on bias for a pitch error (unobservable apart while walking straight), and the height
  # drifted 3.3 cm over 10 m at one seed of three (4 mm with 0.002).
  init_position: 0.01
  init_velocity: 0.05
  init_tilt: 0.002
  init_yaw: 0.01
  init_foot: 0.02
  init_accel_bias: 0.1
  init_gyro_bias: 0.01
  # IMU samples beyond these are rejected and counted (m/s², rad/s; ours: a ±16 g, ±20 rad/s range).
  max_accel: 157.0
  max_gyro: 20.0

# Contact estimation (src/estimation/contact_estimator.cc): a foot is in contact when the ground
# force its leg carries, estimated from the measured joint torques through the leg Jacobian and
# the leg's bias forces (f = J_leg^-T (h_leg - tau_leg)), is above on_force along the vertical, and
# out of contact when it falls below off_force (hysteresis); each change must hold for
# debounce_samples samples (1 kHz). Ours: HyQ stands on ~210 N a foot (85 kg), a crawl's stance
# foot carries 200-400 N, and a swinging leg's own dynamics read as 10-40 N.
contact:
  on_force: 90.0
  off_force: 50.0
  debounce_samples: 3
  # Slip (Camurri et al. 2017's foot-velocity test, as in Pronto): a stance foot whose velocity from
  # the estimate and its leg's joint rates is above slip_speed for slip_samples samples slips, and
  # its kinematics are left out until it holds again. Ours: a holding foot's reads ~1 cm/s (the
  # round foot rolling, the joint-rate noise through the leg: 0.01 rad/s x 0.7 m); a foot on ice
  # slides at tenths of m/s.
  slip_speed: 0.15
  slip_samples: 5

# The simulated proprioceptive sensors (src/sim/proprioception.cc), seeded by sensors.seed.
sensors:
  seed: 1
  imu:
    # White noise: accelerometer m/s²/√Hz, gyroscope rad/s/√Hz. Source: KVH 1775 IMU datasheet (a
    # tactical fibre-optic IMU; HyQ's, Nobili et al. RSS 2017, the paper's ref [49]): accelerometer
    # 0.12 mg/√Hz, gyroscope angle random walk 0.012 °/√h (3.5e-6 rad/s/√Hz).
    accel_noise: 1.2e-3
    gyro_noise: 3.5e-6
    # Bias random walks (m/s³/√Hz, rad/s²/√Hz). Source: the same datasheet's bias instability
    # (accelerometer 0.05 mg, gyroscope 0.1 °/h) as a random walk over ~100 s (ours).
    accel_bias_walk: 5.0e-5
    gyro_bias_walk: 5.0e-8
    # Turn-on biases (base frame): accelerometer m/s², gyroscope rad/s. Ours: larger than the
    # KVH's (±2 mg, 0.5 °/h) so that the filter has biases to learn and the tests can see it
    # learn them (issue 25: roll and pitch gyro biases within 20 % after 30 s).
    accel_bias: [0.02, -0.015, 0.01]
    gyro_bias: [0.002, -0.0015, 0.001]
  encoders:
    # Joint angle noise (rad) and resolution (rad per count). Source: HyQ's relative encoders
    # (Avago AEDA-3300, 80,000 counts per turn: 7.9e-5 rad; Semini et al. 2011); noise ours.
    angle_noise: 1.0e-4
    resolution: 7.85e-5
    # Joint velocity noise, rad/s (ours: a 1 kHz differentiated and filtered encoder).
    velocity_noise: 0.01
  # Joint torque measurement noise, N·m (ours: HyQ's load cells and torque sensors, ~0.5 % of
  # the 150 N·m range).
  torque_noise: 0.5

# Bad sensor data (src/estimation/state_estimator.cc): an encoder whose reading stays the same
# for this many samples in a row is taken as stuck (its leg's kinematics are
# not used, the last good angle is held) until it changes (ours: 20 ms; with the encoders' noise
# a live reading repeats 20 times in a row with probability ~1e-13).
faults:
  encoder_stuck_samples: 20

# The scan-to-map correction (src/estimation/scan_matcher.cc; the paper's ref [49] corrects the
# leg-inertial odometry by LiDAR scan matching): every depth scan, before it is inserted, is
# matched against a reference height grid kept from the first points each cell received (sensed
# map only), on flat patches the terrain map says face up, and the base's height corrected in
# the filter.
scan_correction:
  enabled: true
  # Points used of a scan (of the 160 x 120 rays), and the fewest matched for a correction.
  max_points: 1500
  min_points: 200
  # A point further than this from the map's surface is not matched (an edge, what the map has not
  # seen), m; surfaces facing up to 45 degrees (normal z >= 0.7).
  max_residual: 0.05
  min_normal_z: 0.7
  # A point's height against its reference cell, 1 sigma (the Xtion's ~2 mm and the cell's own
  # mean), and the correction's least sigma (the reference's error is shared by every point, it
  # does not average out; ours), m.
  point_sigma: 0.005
  min_sigma: 0.003
  # A larger height correction than this is not trusted, m (ours: 10x the drift of a course).
  max_correction: 0.05
  # The reference grid: its cell (m; the map's resolution), the points a cell averages before it
  # is frozen (half a second of scans of a patch at 20 Hz), the largest spread of a frozen cell's
  # heights that is still a flat patch (m; twice the Xtion's ~2 mm at 1 m: no edge), and its
  # size in cells per side (modulo addressing: 20 m at 2 cm; ~24 MB).
  ref_cell: 0.02
  ref_points: 10
  ref_spread: 0.004
  ref_size: 1024
  # Only points this close to the sensor are matched or kept, m: the Xtion's error and its
  # disparity step grow as the distance squared (~1.5 mm at 0.6 m, ~4 mm at 1 m, ~1 cm at 1.5 m:
  # the far points of a cell share their quantization, a bias no averaging removes).
  max_range: 1.0
