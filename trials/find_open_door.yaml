name: find the open door
description: >-
  In the seminar room, press d (next door) until the console names an open door, then ask
  for its details with Enter.
participant: P00
scene: scenes/seminar_room.yaml
voice: default
speech: text
steps:
  - wait: {event: scan_done, timeout: 30}
  - task: {name: find the open door, done_when: {said: "open door"}}
  - key: d
  - expect: {said: "open door"}
  - key: enter
  - expect: {said: "door"}
  - keys: [d, d]
  - expect: {said: ["closed door", "open door"]}
  - key: c-c
  - expect: {said: "goodbye"}
