name: count the chairs
description: >-
  In the seminar room (a table, two chairs round it, a cupboard and a bin: five objects),
  step through the objects with o and through level 6 (objects) with 6, listening for
  chairs.
participant: P00
scene: scenes/seminar_room.yaml
voice: default
speech: text
steps:
  - wait: {event: scan_done, timeout: 30}
  - task: {name: find a chair, done_when: {said: chair}}
  - keys: [o, o]
  - expect: {said: "chair"}
  - keys: [o, o, o, o, o, o]
  - expect: {said: "of 5"}
  - keys: ["6", "6"]
  - expect: {said: "chair"}
  - key: a
  - expect: {said: "ahead"}
