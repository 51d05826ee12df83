# Meldingskatalog på norsk bokmål. Se en.yaml: samme nøkler, samme plassholdere.
language: Norsk bokmål

separator: ", "
list_position: "{n} av {total}"

centimetres: {one: "{n} centimeter", other: "{n} centimeter"}
metres: {one: "{n} meter", other: "{n} meter"}
metres_and_a_half: {one: "{n} og en halv meter", other: "{n} og en halv meter"}
steps: {one: "{n} skritt", other: "{n} skritt"}

clock: {one: "klokka {n}", other: "klokka {n}"}
ahead: rett fram
behind: bak
left: til venstre
right: til høyre
degrees_left: {one: "{n} grad til venstre", other: "{n} grader til venstre"}
degrees_right: {one: "{n} grad til høyre", other: "{n} grader til høyre"}

hazard:
  step_up: Trinn opp
  step_down: Trinn ned
  stairs_up: Trapp opp
  stairs_down: Trapp ned
  drop_off: Fallkant
  ramp_up: Rampe opp
  ramp_down: Rampe ned
  low_obstacle: Lavt hinder
  overhang: Hinder i hodehøyde
stair_count: {one: "{n} trinn", other: "{n} trinn"}
height: "{distance} høy"
depth: "{distance} dyp"

object:
  chair: Stol
  table: Bord
  desk: Skrivebord
  sofa: Sofa
  cupboard: Skap
  shelf: Hylle
  bin: Søppelbøtte
  lamp: Lampe
  person: Person
  pole: Stolpe
  bench: Benk
  box: Eske
  unknown: Gjenstand

wall: Vegg
door:
  open: Åpen dør
  closed: Lukket dør
  unknown: Dør
window: Vindu
width: "{distance} bred"
sill: "karm {distance} over gulvet"

scan_done: "Skanning ferdig: {parts}"
count:
  hazards: {one: "{n} fare", other: "{n} farer"}
  walls: {one: "{n} vegg", other: "{n} vegger"}
  doors: {one: "{n} dør", other: "{n} dører"}
  windows: {one: "{n} vindu", other: "{n} vinduer"}
  objects: {one: "{n} gjenstand", other: "{n} gjenstander"}

error:
  no_floor: Fant ikke gulvet
  no_scan: Ingen skanning ennå
  scan_failed: Skanningen mislyktes
  scanner_gone: Skanneren svarer ikke
  nothing: Ingenting å melde
  no_hazards: Fant ingen farer
  no_doors: Fant ingen dører
  no_windows: Fant ingen vinduer
  no_walls: Fant ingen vegger
  no_objects: Fant ingen gjenstander

voice_line: "{name}: stemme {voice}, {rate} ord i minuttet, tonehøyde {pitch}, volum {volume}, ordpause {word_gap}, språk {language}"
voice_sample: "Dette er stemmen {name}. Trinn ned, 1 meter, klokka 12."
