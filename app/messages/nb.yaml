# Meldingskatalog på norsk bokmål. Se en.yaml: samme nøkler, samme plassholdere.
language: Norsk bokmål

separator: ", "
list_position: "{n} av {total}"

centimetres: {one: "{n} centimeter", other: "{n} centimeter"}
metres: {one: "{n} meter", other: "{n} meter"}
metres_and_centimetres: {one: "{n} meter og {cm} centimeter", other: "{n} meter og {cm} centimeter"}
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
  overhang: Utstikkende hinder
  # said in place of a hazard's type: drop_off with unknown_floor, a step that is a kerb
  unknown_floor: Ukjent gulv
  kerb_up: Fortauskant opp
  kerb_down: Fortauskant ned
low_obstacle:
  cable: Ledning
  chair: Lav stol
  table: Lavt bord
  desk: Lav pult
  sofa: Lav sofa
  cupboard: Lavt skap
  shelf: Lav hylle
  bin: Lav søppelbøtte
  lamp: Lav lampe
  person: Noen nede ved gulvet
  pole: Lav stolpe
  bench: Lav benk
  box: Lav eske
  bed: Lav seng
  wardrobe: Lavt skap
  nightstand: Lavt nattbord
  sign: Lavt skilt
stair_count: {one: "{n} trinn", other: "{n} trinn"}
# a ramp's gradient, after its distance and direction
gradient: "{n} prosent stigning"
height: "{distance} høy"
depth: "{distance} dyp"
above_floor: "{distance} over gulvet"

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
  bed: Seng
  wardrobe: Klesskap
  nightstand: Nattbord
  sign: Skilt
  unknown: Gjenstand

wall: Vegg
door:
  open: Åpen dør
  closed: Lukket dør
  unknown: Dør
  possible: Mulig dør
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

# Den tilgjengelige konsollen (app/console). `join` setter flere linjer sammen til én ytring.
console:
  scanner_fallback: "Skanneren på {port} svarer ikke; bruker den simulerte scenen"
  sweep: {one: "Skanner, {n} prosent", other: "Skanner, {n} prosent"}
  join: ". "
  prompt: "guidedog> "
  prompt_list: "liste {filter}> "
  source:
    scene: "Simulert scene: {name}"
    file: "Punktskyfil: {name}"
    scanner: "Skanner på {name}"
    model: "Scenemodell: {name}"
    emulator: "Emulert skanner, scene {name}"
  ready: "Klar. Trykk {keyname} for hjelp"
  scanning: Skanner
  analysing: {one: "Skanning tatt, {n} punkt, analyserer", other: "Skanning tatt, {n} punkter, analyserer"}
  device_retry: "Skanneren er koblet fra, prøver igjen"
  nothing_selected: Ingenting valgt ennå
  no_level: "Ingenting på nivå {n}"
  list_open: {one: "Elementliste, {n} element. Skriv for å filtrere, Escape for å gå ut", other: "Elementliste, {n} elementer. Skriv for å filtrere, Escape for å gå ut"}
  list_filter: {one: "Filter {text}: {n} element", other: "Filter {text}: {n} elementer"}
  list_none: "Ingen elementer passer med {text}"
  list_empty: Elementlisten er tom
  list_closed: Gikk ut av elementlisten
  quadrant:
    ahead: Foran
    right: Til høyre
    behind: Bak
    left: Til venstre
  around_item: "{quadrant}: {item}"
  around_empty: "{quadrant}: ingenting"
  ahead_count: {one: "Foran, {n} ting", other: "Foran, {n} ting"}
  ahead_none: Ingenting foran
  nothing_to_repeat: Ingenting å gjenta
  history: {one: "Historikk, {n} melding", other: "Historikk, {n} meldinger"}
  rate: "Talehastighet {n} ord i minuttet"
  rate_saved: "Talehastighet {n} ord i minuttet, lagret"
  rate_not_saved: "Talehastighet {n} ord i minuttet, ikke lagret: innstillingsfilen kan ikke skrives"
  help: {one: "Hjelp, {n} tast", other: "Hjelp, {n} taster"}
  key_line: "{keyname}: {action}"
  learn_on: "Læremodus: trykk en tast for å høre hva den gjør"
  unknown_key: "{keyname}: ingen handling. Trykk {help} for hjelp"
  goodbye: Ha det
  guide_choose: "Velg noe først, for eksempel en dør med {keyname}, og be så om veiledning"
  guide_none: Ingen veiledning å stoppe
  guide_stopped: Veiledningen er stoppet
  not_walkable: Å gå fungerer bare i en simulert scene
  walked_forward: "Fram {distance}"
  walked_back: "Tilbake {distance}"
  turned_left: {one: "Snudde {n} grad til venstre", other: "Snudde {n} grader til venstre"}
  turned_right: {one: "Snudde {n} grad til høyre", other: "Snudde {n} grader til høyre"}
  bump: "Kollisjon: {what}"
  fall: "Fall: {what}"
  size: "{length} lang, {width} bred, {height} høy"
  length: "{distance} lang"
  key:
    enter: Enter
    space: mellomrom
    escape: Escape
    up: pil opp
    down: pil ned
    left: pil venstre
    right: pil høyre
    tab: Tab
    backspace: tilbake
    plus: pluss
    minus: minus
    question: spørsmålstegn
    shift: "Skift {keyname}"
  action:
    scan: skann på nytt
    next_hazard: neste fare
    previous_hazard: forrige fare
    next_door: neste dør
    previous_door: forrige dør
    next_object: neste gjenstand
    previous_object: forrige gjenstand
    next_wall: neste vegg
    previous_wall: forrige vegg
    next_window: neste vindu
    previous_window: forrige vindu
    level_1: neste fallkant eller trapp
    level_2: neste trinn eller rampe
    level_3: neste lave hinder eller utstikkende hinder
    level_4: neste dør eller vindu
    level_5: neste vegg, etter nivå
    level_6: neste gjenstand, etter nivå
    elements_list: liste over alt, skriv for å filtrere
    details: detaljer om det valgte
    around_me: rundt meg, én ting i hver retning
    ahead: opptil fem ting foran, nærmeste først
    repeat: gjenta siste melding
    history: les opp de siste meldingene
    stop_speech: stopp talen
    faster: raskere tale
    slower: langsommere tale
    help: denne hjelpen
    learn: læremodus, si hva neste tast gjør
    step_forward: ett steg fram
    step_back: ett steg tilbake
    turn_left: snu til venstre
    turn_right: snu til høyre
    guide: led meg til det valgte
    stop_guidance: stopp veiledningen
    continuous: kontinuerlig modus på eller av
    quit: avslutt
  part:
    wall: vegg
    door: dør
    window: vindu
    stairs: trapp
    step: trinn
    ramp: rampe
    drop_off: fallkant
    cable: kabel
    ceiling: tak
    floor: gulv
    chair: stol
    table: bord
    desk: skrivebord
    sofa: sofa
    cupboard: skap
    shelf: hylle
    bin: søppelbøtte
    lamp: lampe
    person: person
    pole: stolpe
    bench: benk
    box: eske
    bag: veske
    bed: seng
    nightstand: nattbord
    shoes: sko
    sign: skilt
    wardrobe: klesskap
    unknown: noe

# Veivisning (app/routes): etapper med svinger og avstander, så elementet.
route:
  join: ". "
  route_to: "Rute til {what}, {distance}"
  turn:
    clock: "Snu mot {direction}"
    sides: "Snu {direction}"
    degrees: "Snu {direction}"
  then_turn:
    clock: "så snu mot {direction}"
    sides: "så snu {direction}"
    degrees: "så snu {direction}"
  turn_around: Snu helt rundt
  then_turn_around: så snu helt rundt
  walk_first: "Gå {distance}"
  walk: "gå {distance}"
  then_walk: "så gå {distance}"
  then_target: "så {what} om {distance}, {direction}"
  arrived: "Framme: {what} om {distance}, {direction}"
  arrived_plain: Framme
  target: målet
  off_route: Utenfor ruten
  warn_unknown: "Obs: ruten går over ukjent gulv"
  warn_hazard: "Obs: ruten går over en fare"
  warn_narrow: "Obs: smal passasje"
  no_route: Fant ingen rute

# Den haptiske kanalen (app/haptics): sies én gang når den valgte utgangen ikke virker.
haptics:
  evdev_missing: "Krafttilbakemelding trenger pakken python-evdev; haptiske signaler logges i stedet"
  no_device: "Fant ingen enhet med krafttilbakemelding; haptiske signaler logges i stedet"
  no_aplay: "Programmet aplay mangler; haptisk lyd skrives bare til en fil"

# `guidedog analyze`: tekstsammendraget av én skanning.
analyze:
  floor: "Gulv ({kind}): skanneren står {distance} over det"
  ceiling: "Tak {distance} over gulvet"
  timing: "{points} punkter, {downsampled} etter nedsampling, analysert på {ms} millisekunder"
  kind: {floor: plant gulv, ramp: en rampe, ground: bakken utendørs}

# De medfølgende scenene (scenes/<navn>.yaml): navn og beskrivelse på norsk, sagt når scenen
# lastes. En scene som mangler her, sies med ordene i sin egen fil.
scenes:
  corridor_doors:
    name: korridor med dører
    description: >-
      En korridor 12 meter lang og 2 meter bred. Dører går ut til begge sider: den første til
      høyre er åpen, den rett overfor lukket, og to til lenger fram. En person står foran.
  living_room:
    name: stue
    description: >-
      En stue på 6 ganger 5 meter: en sofa langs venstre vegg, et lavt bord foran den, en lampe
      i hjørnet og en ledning over gulvet foran til høyre. Et vindu foran.
  office:
    name: rotete kontor
    description: >-
      Et kontor på 8 ganger 6 meter med to pulter og stolene deres, en hylle og et skap langs
      veggene, søppelbøtter, en eske på gulvet og en kollega som står ved døra.
  outdoor_kerb:
    name: fortau med fortauskant
    description: >-
      Utendørs på et fortau. Foran, 2 og en halv meter unna, går en fortauskant 15 centimeter
      ned til veien; en rampe går ned til venstre. En stolpe og en benk står på fortauet.
  seminar_room:
    name: seminarrom
    description: >-
      Et seminarrom på 7 ganger 5 meter med et bord og stoler i midten, et skap i et hjørne,
      en lukket dør foran til høyre og en åpen dør bak til venstre, to vinduer.
  stairs_up:
    name: trapp opp
    description: >-
      En hall på 7 ganger 5 meter. En trapp med seks trinn går opp foran til høyre, fra 2 og en
      halv meter unna; en benk står ved venstre vegg.
  stairwell_down:
    name: trapp ned
    description: >-
      En trappeavsats på 8 ganger 4 meter. Foran, 2 meter unna, går en trapp med fem trinn ned;
      resten av avsatsen er fri, med en søppelbøtte ved venstre vegg.
  table_edge:
    name: bordkant
    description: >-
      En del av et rom, som sky A i artikkelen: skanneren står på forkanten av et bord, så
      gulvet bak det er skjult. En stol står foran, en hylle ved høyre vegg og en dør foran til
      venstre.
  two_rooms:
    name: to rom og en døråpning
    description: >-
      To rom side om side, 10 ganger 5 meter til sammen, forbundet med en døråpning i veggen
      mellom dem, 4 meter foran. Et bord i det innerste rommet og en stol i dette.

# Gå i en simulert scene (app/console).
walking:
  stop: Stopp
  obstacle: Hindring
  obstacle_ahead: "{what} foran, {distance}"
  floor_unseen: Jeg ser ikke gulvet foran
  step_refused: "Jeg ser ikke gulvet foran; steget blir ikke tatt"
  bump_at: "Kollisjon: {what}, i {height} høyde"
  blocked: "Sperret: {what}"
  blocked_by: "Sperret av {what}"
  blocked_then: "{blocked}; {then}"
  a_part: {wall: en vegg, door: en dør, window: et vindu, stairs: en trapp, step: et trinn,
           ramp: en rampe, drop_off: en fallkant, cable: en kabel, ceiling: taket,
           floor: gulvet, chair: en stol, table: et bord, desk: et skrivebord, sofa: en sofa,
           cupboard: et skap, shelf: en hylle, bin: en søppelbøtte, lamp: en lampe,
           person: en person, pole: en stolpe, bench: en benk, box: en eske, bag: en veske,
           bed: en seng, nightstand: et nattbord, shoes: sko, sign: et skilt,
           wardrobe: et klesskap, unknown: noe}
  cane_intro: "Jeg ser ikke gulvet nærmere enn {distance}; kjenn etter med stokken"
  cane_floor: "Stokken: gulv"
  cane_found: "Stopp. Stokken finner {what}"
  cane: {step_down: et trinn ned, stairs_down: en trapp ned, drop: en fallkant,
         step_up: et trinn opp, stairs_up: en trapp opp, obstacle: en hindring}

# Bla som i NVDA og Orca (app/console).
browsing:
  top: Toppen
  bottom: Bunnen
  no_next:
    hazard: Ingen neste fare
    door: Ingen neste dør
    window: Ikke noe neste vindu
    wall: Ingen neste vegg
    object: Ingen neste gjenstand
    item: Ikke mer på dette nivået
  no_previous:
    hazard: Ingen forrige fare
    door: Ingen forrige dør
    window: Ikke noe forrige vindu
    wall: Ingen forrige vegg
    object: Ingen forrige gjenstand
    item: Ikke noe før på dette nivået
  learn_off: Læremodus av
  history_line: "{text}, {index} av {total}"
  history_top: Eldste melding
  history_end: Nyeste melding
  list_type: {one: "{type}: {n} element", other: "{type}: {n} elementer"}
  types:
    all: Alle
    hazard: Farer
    door: Dører
    window: Vinduer
    wall: Vegger
    object: Gjenstander
  action:
    previous_level_1: forrige fall eller trapp
    previous_level_2: forrige trinn eller rampe
    previous_level_3: forrige lave hindring eller overheng
    previous_level_4: forrige dør eller vindu
    previous_level_5: forrige vegg, etter nivå
    previous_level_6: forrige gjenstand, etter nivå
    history_forward: neste linje i historikken

# En skanning som strøm: et tidlig varsel rettet av hele skanningen til slutt, sagt én gang.
stream:
  gone: "Retting: {item}: er ikke der likevel"
  not_urgent: "Retting: {item}: ikke akutt"

# Continuous mode (app/console/continuous.py): only what changed is said.
continuous:
  "on": "Kontinuerlig modus på: skanningene gjentas mens du går; bare endringer sies"
  "off": Kontinuerlig modus av
  new: "Ny: {what}"
  gone: "Borte: {what}"
  moved: "{what}, nå {distance}, {direction}"
