# A 25 cm gap while climbing up 6 cm (paper Fig. 9a; the authors published no file for it).
# Numbers: the IJRR gap25 of reference/terrains.md §3 (start platform top +0.02, floor -0.12,
# min_allowed_height -0.10) with the goal platform raised by 0.06 to top +0.08, as terrains.md
# §10 suggests.
name: gap25_up6
description: A 25 cm gap with the far platform 6 cm higher (paper Fig. 9a)
source: >-
  paper Fig. 9a; geometry from the IJRR gap25 (reference/terrains.md §3, §10) with the goal
  platform +0.06
friction: 0.7
min_allowed_height: -0.10
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 1.45, y: 0.0}  # goal platform centre
boxes:
  # floor x -0.975..3.000, y ±1.30, top -0.12
  - {name: floor, center: [1.0125, 0.0, -0.17], size: [3.975, 2.6, 0.1]}
  # start platform x -0.60..0.60, top +0.02
  - {name: start_platform, center: [0.0, 0.0, -0.05], size: [1.2, 0.8, 0.14]}
  # goal platform x 0.85..2.05, top +0.08 (0.20 above the floor)
  - {name: goal_platform, center: [1.45, 0.0, -0.02], size: [1.2, 0.8, 0.20]}
