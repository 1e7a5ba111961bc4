# Stairs up and down again (Table II "Stairs", Fig. 10 "climbing up and down").
# Numbers: reference/terrains.md §4b (authors' long_stairs.launch): two 14 cm steps up with
# 0.48 m treads, a 0.96 m top at 0.42, two steps down; the stair is 1.0 m wide on a 2.0 m floor.
# We extend the floor end from x = 4.75 to 5.5 so a robot overshooting the goal stays on it.
name: stairs
description: Two 14 cm steps up to a 0.42 m top, two steps down (0.48 m treads)
source: >-
  reference/terrains.md §4b (terrain-server long_stairs.launch); floor extended from x = 4.75
  to 5.5
friction: 0.7
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 4.3, y: 0.0}  # past the last riser (x = 3.68) with all four feet
boxes:
  # floor x -0.75..5.50, y ±1.0, top 0
  - {name: floor, center: [2.375, 0.0, -0.05], size: [6.25, 2.0, 0.1]}
  # up 1: x 0.80..1.28, top 0.14
  - {name: up1, center: [1.04, 0.0, 0.07], size: [0.48, 1.0, 0.14]}
  # up 2: x 1.28..1.76, top 0.28
  - {name: up2, center: [1.52, 0.0, 0.14], size: [0.48, 1.0, 0.28]}
  # top: x 1.76..2.72 (two treads), top 0.42
  - {name: top, center: [2.24, 0.0, 0.21], size: [0.96, 1.0, 0.42]}
  # down 1: x 2.72..3.20, top 0.28
  - {name: down1, center: [2.96, 0.0, 0.14], size: [0.48, 1.0, 0.28]}
  # down 2: x 3.20..3.68, top 0.14
  - {name: down2, center: [3.44, 0.0, 0.07], size: [0.48, 1.0, 0.14]}
