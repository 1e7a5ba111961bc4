# Simulation loop (DESIGN.md "Time and rates in the loop"). The physics timestep itself
# (0.001 s, 1 kHz) is in models/hyq/hyq.xml, with the contact settings.
robot_model: models/hyq/hyq.xml     # MJCF of the robot, relative to the data root
control_rate_hz: 250.0              # WBC rate: the paper's 250 Hz (Sec. VI); up to 1000
log_rate_hz: 100.0                  # rows per simulated second in log.csv
settle_time: 1.0                    # s simulated after the plan ends, before the run stops
# Fall detection (our choice): any trunk/shin contact with the terrain, or
fall_min_base_height: 0.25          # m, base above the terrain under it
fall_max_tilt: 0.8                  # rad (46°), roll or pitch
