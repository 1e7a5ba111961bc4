# Flat ground 12 m long: the state estimator's drift over 10 m of walking (issue 25,
# tests/eval/estimation_closed_loop_test.cc).
name: flat_long
description: Flat ground, 13 m long, for the estimator's drift over 10 m
source: ours (terrains/flat.yaml lengthened)
friction: 0.7
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 10.3, y: 0.0}
boxes:
  - {name: floor, center: [5.0, 0.0, -0.05], size: [13.0, 3.0, 0.1]}
