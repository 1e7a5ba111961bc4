# Seven 22 cm stepping stones between two platforms over a forbidden floor (paper Fig. 9c and
# Table II "S. Stones").
# Numbers: reference/terrains.md §7 (authors' stepping_stones.launch, IJRR commit; the global
# offset (0.12, 0, -0.14) is already included). Each rectangle is read as a solid block from the
# floor (top -0.24) up to its top: platforms top 0 (0.24 tall), stones top -0.08 (0.16 tall,
# 8 cm below the platforms). Stone yaws are the source's radians converted to degrees.
# The floor (-0.24) lies below min_allowed_height (-0.10, IJRR terrain_map.yaml): forbidden.
name: stepping_stones_icy
description: "The seven stepping stones, the square one (stone 6) icy (friction 0.1)"
source: >-
  reference/terrains.md §7 (terrain-server stepping_stones.launch, IJRR commit ae13f70);
  min_allowed_height from the IJRR terrain_map.yaml (reference/hyq-and-authors-parameters.md §2.1)
friction: 0.7
min_allowed_height: -0.10
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 2.13, y: 0.0}  # goal platform centre (terrains.md §8)
boxes:
  # floor x -0.73..3.57, y ±1.25, top -0.24
  - {name: floor, center: [1.42, 0.0, -0.29], size: [4.3, 2.5, 0.1]}
  # start platform x -0.48..0.72, y ±0.40, top 0
  - {name: start_platform, center: [0.12, 0.0, -0.12], size: [1.2, 0.8, 0.24]}
  # goal platform turned by 90°: x 1.73..2.53, y ±0.60, top 0
  - {name: goal_platform, center: [2.13, 0.0, -0.12], size: [1.2, 0.8, 0.24], yaw_deg: 90.0}
  # stones: 0.22 × 0.22, top -0.08; yaw_deg = source yaw [rad] × 180/π
  - {name: stone1, center: [0.970, 0.280, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: 25.2101}   # +0.44 rad
  - {name: stone2, center: [0.935, -0.250, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: -25.2101} # -0.44 rad
  - {name: stone3, center: [1.290, 0.160, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: 20.0535}   # +0.35 rad
  - {name: stone4, center: [1.250, -0.240, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: -12.0321} # -0.21 rad
  - {name: stone5, center: [1.510, 0.430, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: 41.8259}   # +0.73 rad
  - {name: stone6, center: [1.580, 0.100, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: 0.0, friction: 0.1}
  - {name: stone7, center: [1.520, -0.300, -0.16], size: [0.22, 0.22, 0.16], yaw_deg: -5.7296}  # -0.10 rad
