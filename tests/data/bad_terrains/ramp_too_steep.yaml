name: ramp_too_steep
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, center: [0.5, 0.0, -0.05], size: [6.0, 3.0, 0.1]}
ramps:
  - {name: ramp, from: [3.5, 0.0, 0.0], length: 1.0, width: 1.0, angle_deg: 80, thickness: 0.2}
