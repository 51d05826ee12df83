name: corridor with doors
description: >-
  A corridor 12 metres long and 2 metres wide. Doors open off both sides: the first on the
  right is open, the one opposite it closed, and two more further on. A person stands ahead.
scanner:
  position: [1.0, 1.0]
  height: 0.75
  yaw: 0
room:
  outline: [[0, 0], [12, 0], [12, 2], [0, 2]]
  height: 2.5
  wall_thickness: 0.15
openings:
  - {type: door, wall: 0, at: 3.0, width: 0.9, state: open, swing: out}
  - {type: door, wall: 2, at: 9.0, width: 0.9, state: closed}
  - {type: door, wall: 0, at: 7.0, width: 1.0, state: closed}
  - {type: door, wall: 2, at: 5.0, width: 0.9, state: open, swing: out}
objects:
  - {class: person, position: [6.0, 1.2], yaw: 180}
