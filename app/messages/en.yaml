# English message catalogue. Every sentence guidedog says or prints to the user lives here.
# A mapping with "one" and "other" is a plural form: "one" is used for the number 1.
# Placeholders in braces are filled in by app/phrasing; keep them in every translation.
language: English

# Parts of a phrase, joined with `separator`.
separator: ", "
list_position: "{n} of {total}"

# Lengths (rounded by app/phrasing: to the centimetre under 30 centimetres, to 10 centimetres
# from there; distances of a metre or more in half metres up to 10 metres, then whole metres;
# sizes to 10 centimetres, "1 metre 40 centimetres").
centimetres: {one: "{n} centimetre", other: "{n} centimetres"}
metres: {one: "{n} metre", other: "{n} metres"}
metres_and_centimetres: {one: "{n} metre {cm} centimetres", other: "{n} metres {cm} centimetres"}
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
  # said in place of a hazard's type: drop_off with unknown_floor, a step that is a kerb
  unknown_floor: Unknown floor
  kerb_up: Kerb up
  kerb_down: Kerb down
# A low obstacle said as what it is (the model's object_class); others are "Low obstacle".
low_obstacle:
  cable: Cable
  chair: Low chair
  table: Low table
  desk: Low desk
  sofa: Low sofa
  cupboard: Low cupboard
  shelf: Low shelf
  bin: Low bin
  lamp: Low lamp
  person: Someone low down
  pole: Low post
  bench: Low bench
  box: Low box
  bed: Low bed
  wardrobe: Low wardrobe
  nightstand: Low night stand
  sign: Low sign
stair_count: {one: "{n} step", other: "{n} steps"}
# a ramp's gradient, after its distance and direction
gradient: "{n} percent slope"
height: "{distance} high"
depth: "{distance} deep"
above_floor: "{distance} above the floor"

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
  bed: Bed
  wardrobe: Wardrobe
  nightstand: Night stand
  sign: Sign
  unknown: Object

# Structure.
wall: Wall
door:
  open: Open door
  closed: Closed door
  unknown: Door
  possible: Possibly a door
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

# The accessible console (app/console). `join` joins several lines into one utterance.
console:
  scanner_fallback: "The scanner on {port} does not answer; using the simulated scene"
  sweep: {one: "Scanning, {n} percent", other: "Scanning, {n} percent"}
  join: ". "
  prompt: "guidedog> "
  prompt_list: "list {filter}> "
  source:
    scene: "Simulated scene: {name}"
    file: "Cloud file: {name}"
    scanner: "Scanner on {name}"
    model: "Scene model: {name}"
    emulator: "Emulated scanner, scene {name}"
  ready: "Ready. Press {keyname} for help"
  scanning: Scanning
  analysing: {one: "Scan taken, {n} point, analysing", other: "Scan taken, {n} points, analysing"}
  device_retry: "Scanner disconnected, trying again"
  nothing_selected: Nothing selected yet
  no_level: "Nothing at level {n}"
  list_open: {one: "Elements list, {n} item. Type to filter, Escape to leave", other: "Elements list, {n} items. Type to filter, Escape to leave"}
  list_filter: {one: "Filter {text}: {n} item", other: "Filter {text}: {n} items"}
  list_none: "No items match {text}"
  list_empty: The elements list is empty
  list_closed: Left the elements list
  quadrant:
    ahead: Ahead
    right: Right
    behind: Behind
    left: Left
  around_item: "{quadrant}: {item}"
  around_empty: "{quadrant}: nothing"
  ahead_count: {one: "Ahead, {n} thing", other: "Ahead, {n} things"}
  ahead_none: Nothing ahead
  nothing_to_repeat: Nothing to repeat
  history: {one: "History, {n} message", other: "History, {n} messages"}
  rate: "Speech rate {n} words per minute"
  rate_saved: "Speech rate {n} words per minute, saved"
  rate_not_saved: "Speech rate {n} words per minute, not saved: your settings file cannot be written"
  help: {one: "Help, {n} key", other: "Help, {n} keys"}
  key_line: "{keyname}: {action}"
  learn_on: "Learn mode: press a key to hear what it does"
  unknown_key: "{keyname}: no action. Press {help} for help"
  goodbye: Goodbye
  guide_choose: "Choose an item first, for example a door with {keyname}, then ask for guidance"
  guide_none: No guidance to stop
  guide_stopped: Guidance stopped
  not_walkable: Walking works only in a simulated scene
  walked_forward: "Forward {distance}"
  walked_back: "Back {distance}"
  turned_left: {one: "Turned left {n} degree", other: "Turned left {n} degrees"}
  turned_right: {one: "Turned right {n} degree", other: "Turned right {n} degrees"}
  bump: "Bump: {what}"
  fall: "Fall: {what}"
  size: "{length} long, {width} wide, {height} high"
  length: "{distance} long"
  key:
    enter: Enter
    space: space
    escape: Escape
    up: up arrow
    down: down arrow
    left: left arrow
    right: right arrow
    tab: Tab
    backspace: backspace
    plus: plus
    minus: minus
    question: question mark
    shift: "Shift {keyname}"
  action:
    scan: scan again
    next_hazard: next hazard
    previous_hazard: previous hazard
    next_door: next door
    previous_door: previous door
    next_object: next object
    previous_object: previous object
    next_wall: next wall
    previous_wall: previous wall
    next_window: next window
    previous_window: previous window
    level_1: next drop or stairs
    level_2: next step or ramp
    level_3: next low obstacle or overhang
    level_4: next door or window
    level_5: next wall, by level
    level_6: next object, by level
    elements_list: list of everything, type to filter
    details: details of the current item
    around_me: around me, one thing in each direction
    ahead: up to five things ahead, nearest first
    repeat: repeat the last message
    history: read back the last messages
    stop_speech: stop speech
    faster: faster speech
    slower: slower speech
    help: this help
    learn: learn mode, say what the next key does
    step_forward: step forward
    step_back: step back
    turn_left: turn left
    turn_right: turn right
    guide: guide me to the current item
    stop_guidance: stop guidance
    continuous: continuous mode on or off
    quit: quit
  part:
    wall: wall
    door: door
    window: window
    stairs: stairs
    step: step
    ramp: ramp
    drop_off: drop-off
    cable: cable
    ceiling: ceiling
    floor: floor
    chair: chair
    table: table
    desk: desk
    sofa: sofa
    cupboard: cupboard
    shelf: shelf
    bin: bin
    lamp: lamp
    person: person
    pole: pole
    bench: bench
    box: box
    bag: bag
    bed: bed
    nightstand: night stand
    shoes: shoes
    sign: sign
    wardrobe: wardrobe
    unknown: something

# Route guidance (app/routes): legs with turns and distances, then the item.
route:
  join: ". "
  route_to: "Route to {what}, {distance}"
  turn:
    clock: "Turn to {direction}"
    sides: "Turn {direction}"
    degrees: "Turn {direction}"
  then_turn:
    clock: "then turn to {direction}"
    sides: "then turn {direction}"
    degrees: "then turn {direction}"
  turn_around: Turn around
  then_turn_around: then turn around
  walk_first: "Walk {distance}"
  walk: "walk {distance}"
  then_walk: "then walk {distance}"
  then_target: "then {what} at {distance}, {direction}"
  arrived: "Arrived: {what} at {distance}, {direction}"
  arrived_plain: Arrived
  target: the target
  off_route: Off the route
  warn_unknown: "Careful: the route crosses unmapped floor"
  warn_hazard: "Careful: the route crosses a hazard"
  warn_narrow: "Careful: narrow passage"
  no_route: No route found

# The haptic channel (app/haptics): said once when the chosen backend cannot work.
haptics:
  evdev_missing: "Force feedback needs the python-evdev package; haptic cues are logged instead"
  no_device: "No force-feedback device found; haptic cues are logged instead"
  no_aplay: "The aplay program is missing; haptic sound is written to a file only"

# `guidedog analyze`: the plain-text summary of one scan.
analyze:
  floor: "Floor ({kind}): the scanner stands {distance} above it"
  ceiling: "Ceiling {distance} above the floor"
  timing: "{points} points, {downsampled} after downsampling, analysed in {ms} milliseconds"
  kind: {floor: level floor, ramp: a ramp, ground: ground outdoors}

# Walking in a simulated scene (app/console): warnings before a bump or a fall, guidance
# that re-plans.
walking:
  stop: Stop
  obstacle: Obstacle
  obstacle_ahead: "{what} ahead, {distance}"
  floor_unseen: I cannot see the floor ahead
  step_refused: "I cannot see the floor ahead; the step is refused"
  bump_at: "Bump: {what}, at {height}"
  blocked: "Blocked: {what}"
  blocked_by: "Blocked by {what}"
  blocked_then: "{blocked}; {then}"
  a_part: {wall: a wall, door: a door, window: a window, stairs: stairs, step: a step,
           ramp: a ramp, drop_off: a drop-off, cable: a cable, ceiling: the ceiling,
           floor: the floor, chair: a chair, table: a table, desk: a desk, sofa: a sofa,
           cupboard: a cupboard, shelf: a shelf, bin: a bin, lamp: a lamp, person: a person,
           pole: a pole, bench: a bench, box: a box, bag: a bag,
           bed: a bed, nightstand: a night stand, shoes: shoes, sign: a sign,
           wardrobe: a wardrobe, unknown: something}
  cane_intro: "I cannot see the floor within {distance}; check it with your cane"
  cane_floor: "Cane: floor"
  cane_found: "Stop. Your cane finds {what}"
  cane: {step_down: a step down, stairs_down: stairs down, drop: a drop, step_up: a step up,
         stairs_up: stairs up, obstacle: an obstacle}

# Browsing as NVDA and Orca do (app/console): wrapping, history line by line, list types.
browsing:
  top: Top
  bottom: Bottom
  no_next:
    hazard: No next hazard
    door: No next door
    window: No next window
    wall: No next wall
    object: No next object
    item: No next item at this level
  no_previous:
    hazard: No previous hazard
    door: No previous door
    window: No previous window
    wall: No previous wall
    object: No previous object
    item: No previous item at this level
  learn_off: Learn mode off
  history_line: "{text}, {index} of {total}"
  history_top: Oldest message
  history_end: Newest message
  list_type: {one: "{type}: {n} item", other: "{type}: {n} items"}
  types:
    all: All
    hazard: Hazards
    door: Doors
    window: Windows
    wall: Walls
    object: Objects
  action:
    previous_level_1: previous drop or stairs
    previous_level_2: previous step or ramp
    previous_level_3: previous low obstacle or overhang
    previous_level_4: previous door or window
    previous_level_5: previous wall, by level
    previous_level_6: previous object, by level
    history_forward: next line of the history

# A scan as a stream: an early warning revised by the full scan at the end, said once.
stream:
  gone: "Correction: {item}: not there after all"
  not_urgent: "Correction: {item}: not urgent"

# Continuous mode (app/console/continuous.py): only what changed is said.
continuous:
  "on": "Continuous mode on: scans repeat while you walk; only changes are said"
  "off": Continuous mode off
  new: "New: {what}"
  gone: "Gone: {what}"
  moved: "{what}, now {distance}, {direction}"
