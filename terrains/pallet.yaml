# A single 14 cm pallet to step onto and off again (Table II "Pallet").
# Numbers: reference/terrains.md §5 (authors' pallet.launch, added the day of the IJRR commit):
# floor x -0.60..3.00, y ±1.50, top 0; pallet x 0.75..1.95, y ±1.00, top 0.14.
# We extend the floor to x = 4.0 so a robot overshooting the goal stays on the world.
name: pallet
description: One 14 cm pallet (1.2 m long, 2 m wide) to climb onto and step down from
source: >-
  reference/terrains.md §5 (terrain-server pallet.launch, commit a629721); floor extended from
  x = 3.0 to 4.0
friction: 0.7
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 2.6, y: 0.0}  # past the pallet (x = 1.95) with all four feet
boxes:
  # floor x -0.60..4.00, y ±1.50, top 0
  - {name: floor, center: [1.7, 0.0, -0.05], size: [4.6, 3.0, 0.1]}
  # pallet x 0.75..1.95, y ±1.00, top 0.14
  - {name: pallet, center: [1.35, 0.0, 0.07], size: [1.2, 2.0, 0.14]}
