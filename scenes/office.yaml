name: cluttered office
description: >-
  An office 8 by 6 metres with two desks and their chairs, a shelf and a cupboard along the
  walls, bins, a box on the floor, and a colleague standing by the door.
scanner:
  position: [1.5, 3.0]
  height: 0.75
  yaw: 10
  tilt: [-1.0, 2.0]
room:
  outline: [[0, 0], [8, 0], [8, 6], [0, 6]]
  height: 2.8
openings:
  - {type: door, wall: 1, at: 4.5, width: 0.9, state: closed}
  - {type: window, wall: 2, at: 4.0, width: 2.0, sill: 0.9, top: 2.2}
  - {type: window, wall: 0, at: 4.0, width: 1.5, sill: 1.0, top: 2.2}
objects:
  - {class: desk, position: [4.0, 1.0], size: [1.4, 0.7, 0.74], yaw: 0}
  - {class: chair, position: [4.0, 1.8], yaw: -90}
  - {class: desk, position: [4.5, 5.0], size: [1.4, 0.7, 0.74], yaw: 0}
  - {class: chair, position: [4.5, 4.2], yaw: 90}
  - {class: shelf, position: [7.7, 1.5], size: [0.9, 0.35, 1.8], yaw: 90}
  - {class: cupboard, position: [0.5, 0.4], size: [0.8, 0.5, 1.9]}
  - {class: bin, position: [2.6, 0.4]}
  - {class: bin, position: [6.0, 5.6]}
  - {class: box, position: [6.0, 2.6], size: [0.5, 0.4, 0.3], yaw: 30}
  - {class: person, position: [7.0, 3.6], yaw: 180}
