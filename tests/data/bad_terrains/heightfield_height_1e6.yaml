name: heightfield_height_1e6
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, center: [0.5, 0.0, -0.05], size: [6.0, 3.0, 0.1]}
heightfields:
  - {name: hf, center: [3.5, 0.0], size: [1.0, 1.0], base_z: 0.0, rows: 2, cols: 2, heights: [0, 1e6, 0, 0]}
