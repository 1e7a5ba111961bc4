# A 25 cm gap while climbing down 12 cm (paper Fig. 9b; the authors published no file for it).
# Numbers: the IJRR gap25 of reference/terrains.md §3 with a 12 cm height difference. Lowering
# the goal platform by 0.12 would leave it only 2 cm above the floor (no gap at all), so we raise
# the start platform instead: start top +0.14, goal top +0.02 (as in IJRR gap25), floor -0.12
# (below min_allowed_height -0.10): the gap is 26 cm deep below the start, 14 cm below the goal.
name: gap25_down12
description: A 25 cm gap with the far platform 12 cm lower (paper Fig. 9b)
source: >-
  paper Fig. 9b; geometry from the IJRR gap25 (reference/terrains.md §3, §10) with the start
  platform +0.12 so that the goal is 0.12 lower and still 0.14 above the floor
friction: 0.7
min_allowed_height: -0.10
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 1.45, y: 0.0}  # goal platform centre
boxes:
  # floor x -0.975..3.000, y ±1.30, top -0.12
  - {name: floor, center: [1.0125, 0.0, -0.17], size: [3.975, 2.6, 0.1]}
  # start platform x -0.60..0.60, top +0.14 (0.26 above the floor)
  - {name: start_platform, center: [0.0, 0.0, 0.01], size: [1.2, 0.8, 0.26]}
  # goal platform x 0.85..2.05, top +0.02
  - {name: goal_platform, center: [1.45, 0.0, -0.05], size: [1.2, 0.8, 0.14]}
