name: stairwell going down
description: >-
  A landing 8 by 4 metres. Ahead, 2 metres away, a flight of five steps goes down; the rest
  of the landing is clear, with a bin by the left wall.
scanner:
  position: [1.5, 2.0]
  height: 0.75
  yaw: 0
  tilt: [0, 1.0]
room:
  outline: [[0, 0], [8, 0], [8, 4], [0, 4]]
  height: 3.0
floor:
  - {type: stairs_down, region: [3.5, 1.0, 6.5, 3.0], direction: 0, steps: 5, rise: 0.17, run: 0.3}
objects:
  - {class: bin, position: [1.0, 3.6]}
