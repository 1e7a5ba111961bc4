# A 35 cm gap between two platforms.
# Numbers: reference/terrains.md §3, the gap35 row (authors' gap/gap35.launch; not retuned in the
# IJRR commit): platforms top 0.14 on a floor at 0; start x -0.60..0.60, goal x 0.95..2.15,
# both 0.8 m wide; floor x -0.90..2.45, y ±0.80.
# min_allowed_height: the IJRR -0.10 would allow this floor, so we put the threshold where it
# sits in the IJRR gap15/gap25 files, 2 cm above the floor (and 12 cm below the platforms):
# 0.02. The gap bottom and the floor beside the platforms are then forbidden, as there.
# We extend the floor end from x = 2.45 to 3.0.
name: gap35
description: A 35 cm gap, 14 cm deep, between two 0.8 m wide platforms
source: >-
  reference/terrains.md §3 (terrain-server gap/gap35.launch); min_allowed_height placed
  relative to the floor as in the IJRR gap files; floor extended to x = 3.0
friction: 0.7
min_allowed_height: 0.02
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 1.55, y: 0.0}  # goal platform centre (terrains.md §8)
boxes:
  # floor x -0.90..3.00, y ±0.80, top 0
  - {name: floor, center: [1.05, 0.0, -0.05], size: [3.9, 1.6, 0.1]}
  # start platform x -0.60..0.60, top 0.14
  - {name: start_platform, center: [0.0, 0.0, 0.07], size: [1.2, 0.8, 0.14]}
  # goal platform x 0.95..2.15, top 0.14
  - {name: goal_platform, center: [1.55, 0.0, 0.07], size: [1.2, 0.8, 0.14]}
