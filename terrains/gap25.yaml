# A 25 cm gap between two platforms (Table II "Gap", Fig. 12; the IJRR gap25).
# Numbers: reference/terrains.md §3 (authors' gap/gap25.launch, IJRR commit: offset z -0.12):
# start platform x -0.60..0.60, goal platform x 0.85..2.05, both 0.8 m wide with top +0.02;
# floor x -0.975..2.325, y ±1.30, top -0.12, below min_allowed_height (-0.10, IJRR
# terrain_map.yaml), so the gap bottom and the floor beside the platforms are forbidden.
# We extend the floor end from x = 2.325 to 3.0 (forbidden anyway).
name: gap25
description: A 25 cm gap, 14 cm deep, between two 0.8 m wide platforms (IJRR gap25)
source: >-
  reference/terrains.md §3 (terrain-server gap/gap25.launch, IJRR commit ae13f70);
  min_allowed_height from the IJRR terrain_map.yaml; floor extended to x = 3.0
friction: 0.7
min_allowed_height: -0.10
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 1.45, y: 0.0}  # goal platform centre (terrains.md §8)
boxes:
  # floor x -0.975..3.000, y ±1.30, top -0.12
  - {name: floor, center: [1.0125, 0.0, -0.17], size: [3.975, 2.6, 0.1]}
  # start platform x -0.60..0.60, top +0.02
  - {name: start_platform, center: [0.0, 0.0, -0.05], size: [1.2, 0.8, 0.14]}
  # goal platform x 0.85..2.05, top +0.02
  - {name: goal_platform, center: [1.45, 0.0, -0.05], size: [1.2, 0.8, 0.14]}
