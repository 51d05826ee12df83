name: table edge
description: >-
  Part of a room, like the paper's cloud A: the scanner stands at the front edge of a table,
  so the floor behind it is hidden. A chair stands ahead, a shelf by the right wall, a door
  ahead on the left.
scanner:
  position: [1.6, 2.0]
  height: 0.95
  yaw: 0
  tilt: [1.5, 0]
room:
  outline: [[0, 0], [6, 0], [6, 4], [0, 4]]
  height: 2.6
  wall_thickness: 0.12
openings:
  - {type: door, wall: 2, at: 1.5, width: 0.9, state: closed}
objects:
  - {class: table, position: [1.0, 2.0], size: [1.2, 0.8, 0.74], yaw: 0}
  - {class: chair, position: [3.2, 1.5], yaw: 180}
  - {class: shelf, position: [4.0, 0.25], size: [0.9, 0.35, 1.8]}
  - {class: box, position: [4.5, 2.8], size: [0.4, 0.3, 0.3], yaw: 20}
