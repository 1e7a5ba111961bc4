# The mixed course of the paper's HyQ experiment with on-line mapping (Fig. 13/14): a 10° ramp,
# then a 15 cm gap, then a 15 cm step up. The authors published no file for it
# (reference/terrains.md §10), so the lengths are ours:
#   start platform x -1.00..0.60 (top 0), ramp x 0.60..1.734 (10°, rising 0.20),
#   landing x 1.734..2.55 (top 0.20), gap x 2.55..2.70 (15 cm), platform x 2.70..3.30 (top 0.20),
#   step up 0.15 at x = 3.30 to a top at 0.35 until x = 5.0. Everything is 1.0 m wide.
# As in the IJRR gap and stepping-stone files, the floor (top -0.24) lies below
# min_allowed_height (-0.10), so the gap bottom and the sides are forbidden footholds.
name: course
description: A 10° ramp up 20 cm, a 15 cm gap, then a 15 cm step up (paper Fig. 13)
source: >-
  paper Fig. 13/14 (only the 10° ramp, the 15 cm gap and the 15 cm step are given); lengths
  chosen by us; floor and min_allowed_height as in the IJRR files (reference/terrains.md §3, §7)
friction: 0.7
min_allowed_height: -0.10
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 4.3, y: 0.0}  # on the top step, all four feet past the riser at x = 3.30
boxes:
  # floor x -1.00..5.00, y ±1.25, top -0.24
  - {name: floor, center: [2.0, 0.0, -0.29], size: [6.0, 2.5, 0.1]}
  # start platform x -1.00..0.60, top 0
  - {name: start_platform, center: [-0.2, 0.0, -0.12], size: [1.6, 1.0, 0.24]}
  # landing after the ramp: x 1.734256..2.55, top 0.20
  - {name: landing, center: [2.142128, 0.0, -0.02], size: [0.815744, 1.0, 0.44]}
  # after the 15 cm gap: x 2.70..3.30, top 0.20
  - {name: gap_far_side, center: [3.0, 0.0, -0.02], size: [0.6, 1.0, 0.44]}
  # the 15 cm step: x 3.30..5.00, top 0.35
  - {name: step, center: [4.15, 0.0, 0.055], size: [1.7, 1.0, 0.59]}
ramps:
  # 10°, length 0.20 / tan(10°) = 1.134256 m in plan: rises exactly 0.20
  - {name: ramp, from: [0.6, 0.0, 0.0], length: 1.134256, width: 1.0, angle_deg: 10.0,
     yaw_deg: 0.0, thickness: 0.3}
