name: seminar room
description: >-
  A seminar room of 7 by 5 metres with a table and chairs in the middle, a cupboard in a
  corner, a closed door ahead on the right and an open door behind on the left, two windows.
scanner:
  position: [2.0, 2.5]
  height: 0.75
  yaw: 0
  tilt: [0, 0]
room:
  outline: [[0, 0], [7, 0], [7, 5], [0, 5]]
  height: 2.7
  ceiling: true
  wall_thickness: 0.12
openings:
  - {type: door, wall: 0, at: 5.5, width: 0.9, height: 2.05, state: closed}
  - {type: door, wall: 2, at: 5.0, width: 0.9, state: open, swing: into}
  - {type: window, wall: 1, at: 2.5, width: 1.2, sill: 0.9, top: 2.1}
  - {type: window, wall: 2, at: 2.0, width: 1.4, sill: 0.9, top: 2.1}
objects:
  - {class: table, position: [4.2, 2.4], size: [1.4, 0.8, 0.74], yaw: 0}
  - {class: chair, position: [4.0, 1.65], yaw: 90}
  - {class: chair, position: [4.6, 3.15], yaw: -90}
  - {class: cupboard, position: [0.6, 0.35], size: [1.0, 0.5, 1.9]}
  - {class: bin, position: [0.5, 4.5]}
