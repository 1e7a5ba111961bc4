# A 15° ramp, 2.0 m long in plan view, between a flat start and a flat top (the paper's
# simulations climb "ramps up to 20 degrees" with friction 0.7, Sec. VI; no file was published,
# reference/terrains.md §10, so the lengths are ours).
#   floor x -1.50..5.00, y ±1.50, top 0 (the start area and the ground beside the ramp);
#   ramp x 0.60..2.60, 1.6 m wide, rising 2.0 tan(15°) = 0.535898;
#   top landing x 2.60..4.60, 1.6 m wide, top 0.535898.
name: ramp15_mu05
description: "The 15 degree ramp with friction 0.5 (issue 26, low friction)"
source: >-
  paper Sec. VI ("ramps up to 20 degrees", friction 0.7); lengths chosen by us
  (reference/terrains.md §10: no published file)
friction: 0.5
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 3.6, y: 0.0}  # on the top landing, all four feet past the ramp's end
boxes:
  # floor x -1.50..5.00, y ±1.50, top 0
  - {name: floor, center: [1.75, 0.0, -0.05], size: [6.5, 3.0, 0.1]}
  # top landing x 2.60..4.60, solid from the floor up to 0.535898
  - {name: landing, center: [3.6, 0.0, 0.267949], size: [2.0, 1.6, 0.535898]}
ramps:
  - {name: ramp, from: [0.6, 0.0, 0.0], length: 2.0, width: 1.6, angle_deg: 15.0,
     yaw_deg: 0.0, thickness: 0.1}
