name: plan_area_too_large
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, center: [0.5, 0.0, -0.05], size: [6.0, 3.0, 0.1]}
  - {name: a, center: [90.0, 90.0, 0.0], size: [1.0, 1.0, 0.1]}
  - {name: b, center: [-90.0, -90.0, 0.0], size: [1.0, 1.0, 0.1]}
