name: unknown_field
description: bad input case
source: tests/data/bad_terrains (issue 26)
colour: red
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, center: [0.5, 0.0, -0.05], size: [6.0, 3.0, 0.1]}
