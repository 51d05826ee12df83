name: two rooms and a doorway
description: >-
  Two rooms side by side, 10 by 5 metres in all, joined by a doorway in the wall between
  them, 4 metres ahead. A table in the far room, a chair in this one.
scanner:
  position: [1.5, 2.5]
  height: 0.75
  yaw: 0
room:
  outline: [[0, 0], [10, 0], [10, 5], [0, 5]]
  height: 2.7
openings:
  - {type: door, wall: 2, at: 8.0, width: 0.9, state: closed}
objects:
  - {class: chair, position: [2.5, 1.0], yaw: 90}
  - {class: table, position: [7.5, 2.5], size: [1.2, 0.8, 0.74]}
extra:
  - {type: box, center: [5.06, 1.05, 1.35], size: [0.12, 2.1, 2.7], label: wall}
  - {type: box, center: [5.06, 4.05, 1.35], size: [0.12, 1.9, 2.7], label: wall}
  - {type: box, center: [5.06, 2.55, 2.38], size: [0.12, 1.0, 0.64], label: wall}
