name: boxes_a_map
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
boxes: {name: floor}
