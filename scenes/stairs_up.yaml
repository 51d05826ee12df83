name: stairs going up
description: >-
  A hall 7 by 5 metres. Stairs of six steps go up ahead on the right, starting 2 and a half
  metres away; a bench stands by the left wall.
scanner:
  position: [1.5, 2.5]
  height: 0.75
  yaw: 0
room:
  outline: [[0, 0], [7, 0], [7, 5], [0, 5]]
  height: 3.2
floor:
  - {type: stairs_up, start: [4.0, 1.6], width: 1.6, direction: 0, steps: 6, rise: 0.17, run: 0.3}
objects:
  - {class: bench, position: [2.5, 4.6], yaw: 0}
