name: walk to the door without a collision
description: >-
  In the seminar room the open door is two and a half metres to the left. Find it with d,
  turn left a quarter turn and walk to it without bumping into anything.
participant: P00
scene: scenes/seminar_room.yaml
voice: default
speech: text
steps:
  - wait: {event: scan_done, timeout: 30}
  - key: d
  - expect: {said: "open door"}
  - task: {name: reach the open door, done_when: {near: door-1, within: 0.8}}
  - walk: {turn: 90}
  - walk: {forward: 1.0}
  - walk: {forward: 1.0}
  - expect: {not_said: ["bump", "fall"], collisions: 0}
  - key: enter
  - expect: {said: "open door"}
