name: living room
description: >-
  A living room 6 by 5 metres: a sofa along the left wall, a low table in front of it, a
  lamp in the corner, and a cable across the floor ahead on the right. A window ahead.
scanner:
  position: [1.5, 2.0]
  height: 0.75
  yaw: 0
room:
  outline: [[0, 0], [6, 0], [6, 5], [0, 5]]
  height: 2.5
openings:
  - {type: window, wall: 1, at: 2.5, width: 1.6, sill: 0.8, top: 2.1}
  - {type: door, wall: 3, at: 2.5, width: 0.9, state: open, swing: into}
floor:
  - {type: cable, from: [2.2, 0.6], to: [3.6, 1.4], diameter: 0.02}
objects:
  - {class: sofa, position: [3.0, 4.45], yaw: 180}
  - {class: table, position: [3.0, 3.2], size: [1.0, 0.6, 0.45], yaw: 0}
  - {class: lamp, position: [5.6, 4.6]}
  - {class: cupboard, position: [5.7, 1.0], size: [0.5, 1.2, 1.2], yaw: 0}
