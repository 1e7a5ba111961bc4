# Flat ground.
# Numbers: reference/terrains.md §2 (authors' terrain-server launch/flat_terrain.launch, IJRR
# values): floor x -2.40..3.58 (5.98 m), y ±0.75, top z = 0. We widen the floor to y ±1.5 so a
# robot that drifts sideways cannot walk off the world; the surface height is unchanged.
name: flat_mu04
description: "Flat ground with friction 0.4 (issue 26, low friction)"
source: >-
  reference/terrains.md §2 (terrain-server flat_terrain.launch, IJRR commit ae13f70);
  floor widened from 1.5 m to 3.0 m
friction: 0.4
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 2.5, y: 0.0}
boxes:
  # x -2.40..3.58, top z 0 (a 10 cm slab)
  - {name: floor, center: [0.59, 0.0, -0.05], size: [5.98, 3.0, 0.1]}
