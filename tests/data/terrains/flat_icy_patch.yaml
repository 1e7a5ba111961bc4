# Flat ground with an icy patch (friction 0.1) across the robot's straight path, 30 cm long in x,
# 40 cm wide, centred on the line to the goal, flush with the floor (issue 26, friction: the
# planner steps around it rather than finding it by slipping). Ours.
name: flat_icy_patch
description: Flat ground with a 0.3 x 0.4 m icy patch (friction 0.1) on the straight path
source: ours (the flat terrain of reference/terrains.md §2 with a patch)
friction: 0.7
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 2.5, y: 0.0}
boxes:
  - {name: floor, center: [0.59, 0.0, -0.05], size: [5.98, 3.0, 0.1]}
  # the patch: 1 mm above the floor, so it is the top surface there
  - {name: ice, center: [1.25, 0.32, -0.0495], size: [0.3, 0.4, 0.1], friction: 0.1}
