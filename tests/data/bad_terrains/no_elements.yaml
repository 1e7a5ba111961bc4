name: no_elements
description: bad input case
source: tests/data/bad_terrains (issue 26)
start: {x: 0.0, y: 0.0}
goal: {x: 2.0, y: 0.0}
