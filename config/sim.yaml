# Simulation loop (DESIGN.md "Time and rates in the loop"). The physics timestep itself
# (0.001 s, 1 kHz) is in models/hyq/hyq.xml, with the contact settings.
robot_model: models/hyq/hyq.xml     # MJCF of the robot, relative to the data root
control_rate_hz: 250.0              # WBC rate: the paper's 250 Hz (Sec. VI); up to 1000
log_rate_hz: 100.0                  # rows per simulated second in log.csv; [1, 1000]
settle_time: 1.0                    # s simulated after the plan ends, before the run stops; [0, 60]
# Fall detection (our choice): any trunk/shin contact with the terrain, or
fall_min_base_height: 0.25          # m, base above the terrain under it; [0.01, 1]
fall_max_tilt: 0.8                  # rad (46°), roll or pitch; [0.01, 1.57]
# A model error of the simulated robot only (issue 26 item 5; --payload KG[,X,Y,Z] and
# --mass-error S on run and bench set these): the controller's model (robot/, from the same MJCF)
# keeps the nominal masses, so the WBC meets the error as a real robot meets an unmodelled load.
model_error:
  mass_scale: 1.0                   # every link's mass and inertia × this; [0.5, 2]
  payload_kg: 0.0                   # a point payload on the trunk, kg; [0, 100]
  payload_offset: [0.0, 0.0, 0.0]   # where, m from the trunk's CoM in the trunk frame; |·| ≤ 1
# Gaussian noise on the joint torques the actuators apply (issue 26 item 5), N·m standard
# deviation, a new draw every physics step; the controller does not see it. Ours: 0 (off).
torque_noise:
  std: 0.0       # [0, 100]
  seed: 1
