name: missing_box_center
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, size: [6.0, 3.0, 0.1]}
