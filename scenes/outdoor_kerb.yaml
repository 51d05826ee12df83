name: pavement with a kerb
description: >-
  Outdoors on a pavement. Ahead, 2 and a half metres away, a kerb drops 15 centimetres to the
  road; a ramp leads down on the left. A pole and a bench stand on the pavement.
scanner:
  position: [0.0, 0.0]
  height: 0.75
  yaw: 0
  tilt: [2.0, -1.5]
ground: 30
floor:
  - {type: drop_off, region: [2.5, -10, 14, 10], depth: 0.15}
  - {type: ramp, region: [2.5, 1.5, 3.7, 3.0], direction: 0, drop: 0.15}
objects:
  - {class: pole, position: [1.5, -1.5], height: 3.0}
  - {class: bench, position: [-1.0, 2.0], yaw: 0}
  - {class: person, position: [6.0, -2.0]}
