# English message catalogue. Every sentence guidedog says or prints to the user lives here.
# A mapping with "one" and "other" is a plural form: "one" is used for the number 1.
# Placeholders in braces are filled in by app/phrasing; keep them in every translation.
language: English

# Parts of a phrase, joined with `separator`.
separator: ", "
list_position: "{n} of {total}"

# Distances (rounded by app/phrasing: under 1 metre in tens of centimetres, up to 10 metres
# in half metres, then whole metres).
centimetres: {one: "{n} centimetre", other: "{n} centimetres"}
metres: {one: "{n} metre", other: "{n} metres"}
metres_and_a_half: {one: "{n} and a half metres", other: "{n} and a half metres"}
steps: {one: "{n} step", other: "{n} steps"}

# Directions: clock face, sides or degrees (positive bearing is to the left).
clock: {one: "{n} o'clock", other: "{n} o'clock"}
ahead: ahead
behind: behind
left: to the left
right: to the right
degrees_left: {one: "{n} degree left", other: "{n} degrees left"}
degrees_right: {one: "{n} degree right", other: "{n} degrees right"}

# Hazards: the hazard word always comes first.
hazard:
  step_up: Step up
  step_down: Step down
  stairs_up: Stairs up
  stairs_down: Stairs down
  drop_off: Drop-off
  ramp_up: Ramp up
  ramp_down: Ramp down
  low_obstacle: Low obstacle
  overhang: Overhang
stair_count: {one: "{n} step", other: "{n} steps"}
height: "{distance} high"
depth: "{distance} deep"

# Objects.
object:
  chair: Chair
  table: Table
  desk: Desk
  sofa: Sofa
  cupboard: Cupboard
  shelf: Shelf
  bin: Bin
  lamp: Lamp
  person: Person
  pole: Pole
  bench: Bench
  box: Box
  unknown: Object

# Structure.
wall: Wall
door:
  open: Open door
  closed: Closed door
  unknown: Door
window: Window
width: "{distance} wide"
sill: "sill {distance} high"

# Scan summary; windows are named only when there are some.
scan_done: "Scan done: {parts}"
count:
  hazards: {one: "{n} hazard", other: "{n} hazards"}
  walls: {one: "{n} wall", other: "{n} walls"}
  doors: {one: "{n} door", other: "{n} doors"}
  windows: {one: "{n} window", other: "{n} windows"}
  objects: {one: "{n} object", other: "{n} objects"}

# Errors and empty results (always said, never silence).
error:
  no_floor: No floor found
  no_scan: No scan yet
  scan_failed: Scan failed
  scanner_gone: The scanner is not answering
  nothing: Nothing to call out
  no_hazards: No hazards found
  no_doors: No doors found
  no_windows: No windows found
  no_walls: No walls found
  no_objects: No objects found

# `guidedog voices`.
voice_line: "{name}: voice {voice}, {rate} words per minute, pitch {pitch}, volume {volume}, word gap {word_gap}, language {language}"
voice_sample: "This is the {name} voice. Step down, 1 metre, 12 o'clock."
