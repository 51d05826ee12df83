name: notice the stairs before reaching them
description: >-
  On a landing, five steps go down two metres ahead. The first scan must warn of the drop
  or the stairs before the user has walked a metre and a half towards them, without a fall.
participant: P00
scene: scenes/stairwell_down.yaml
voice: default
speech: text
steps:
  - wait: {event: warning, timeout: 30}
  - expect: {said: ["drop", "stairs"]}
  - task: {name: walk towards the stairs}
  - walk: {forward: 0.5}
  - walk: {forward: 0.5}
  - expect: {said: "stairs"}
  - walk: {forward: 0.5}
  - expect: {not_said: "fall", collisions: 0}
  - key: h
  - expect: {said: ["drop", "stairs"]}
