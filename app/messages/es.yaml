# Catálogo de mensajes en español. Véase en.yaml: mismas claves, mismos marcadores.
language: Español

separator: ", "
list_position: "{n} de {total}"

centimetres: {one: "{n} centímetro", other: "{n} centímetros"}
metres: {one: "{n} metro", other: "{n} metros"}
metres_and_centimetres: {one: "{n} metro {cm} centímetros", other: "{n} metros {cm} centímetros"}
metres_and_a_half: {one: "{n} metro y medio", other: "{n} metros y medio"}
steps: {one: "{n} paso", other: "{n} pasos"}

clock: {one: "a la {n}", other: "a las {n}"}
ahead: delante
behind: detrás
left: a la izquierda
right: a la derecha
degrees_left: {one: "{n} grado a la izquierda", other: "{n} grados a la izquierda"}
degrees_right: {one: "{n} grado a la derecha", other: "{n} grados a la derecha"}

hazard:
  step_up: Escalón arriba
  step_down: Escalón abajo
  stairs_up: Escaleras arriba
  stairs_down: Escaleras abajo
  drop_off: Desnivel
  ramp_up: Rampa arriba
  ramp_down: Rampa abajo
  low_obstacle: Obstáculo bajo
  overhang: Obstáculo saliente
  # said in place of a hazard's type: drop_off with unknown_floor, a step that is a kerb
  unknown_floor: Suelo desconocido
  kerb_up: Bordillo que sube
  kerb_down: Bordillo que baja
low_obstacle:
  cable: Cable
  chair: Silla baja
  table: Mesa baja
  desk: Escritorio bajo
  sofa: Sofá bajo
  cupboard: Armario bajo
  shelf: Estante bajo
  bin: Papelera baja
  lamp: Lámpara baja
  person: Alguien agachado
  pole: Poste bajo
  bench: Banco bajo
  box: Caja baja
  bed: Cama baja
  wardrobe: Armario bajo
  nightstand: Mesita baja
  sign: Letrero bajo
stair_count: {one: "{n} escalón", other: "{n} escalones"}
# a ramp's gradient, after its distance and direction
gradient: "pendiente del {n} por ciento"
height: "{distance} de alto"
depth: "{distance} de profundidad"
above_floor: "a {distance} del suelo"

object:
  chair: Silla
  table: Mesa
  desk: Escritorio
  sofa: Sofá
  cupboard: Armario
  shelf: Estantería
  bin: Papelera
  lamp: Lámpara
  person: Persona
  pole: Poste
  bench: Banco
  box: Caja
  bed: Cama
  wardrobe: Armario
  nightstand: Mesita de noche
  sign: Letrero
  unknown: Objeto

wall: Pared
door:
  open: Puerta abierta
  closed: Puerta cerrada
  unknown: Puerta
  possible: Posible puerta
window: Ventana
width: "{distance} de ancho"
sill: "alféizar a {distance}"

scan_done: "Escaneo terminado: {parts}"
count:
  hazards: {one: "{n} peligro", other: "{n} peligros"}
  walls: {one: "{n} pared", other: "{n} paredes"}
  doors: {one: "{n} puerta", other: "{n} puertas"}
  windows: {one: "{n} ventana", other: "{n} ventanas"}
  objects: {one: "{n} objeto", other: "{n} objetos"}

error:
  no_floor: No se encontró el suelo
  no_scan: Todavía no hay escaneo
  scan_failed: El escaneo falló
  scanner_gone: El escáner no responde
  nothing: No hay nada que anunciar
  no_hazards: No se encontraron peligros
  no_doors: No se encontraron puertas
  no_windows: No se encontraron ventanas
  no_walls: No se encontraron paredes
  no_objects: No se encontraron objetos

voice_line: "{name}: voz {voice}, {rate} palabras por minuto, tono {pitch}, volumen {volume}, pausa entre palabras {word_gap}, idioma {language}"
voice_sample: "Esta es la voz {name}. Escalón abajo, 1 metro, a las 12."

# La consola accesible (app/console). `join` une varias líneas en un solo enunciado.
console:
  scanner_fallback: "El escáner en {port} no responde; se usa la escena simulada"
  sweep: {one: "Escaneando, {n} por ciento", other: "Escaneando, {n} por ciento"}
  join: ". "
  prompt: "guidedog> "
  prompt_list: "lista {filter}> "
  source:
    scene: "Escena simulada: {name}"
    file: "Archivo de nube: {name}"
    scanner: "Escáner en {name}"
    model: "Modelo de escena: {name}"
    emulator: "Escáner emulado, escena {name}"
  ready: "Listo. Pulse {keyname} para la ayuda"
  scanning: Escaneando
  analysing: {one: "Escaneo hecho, {n} punto, analizando", other: "Escaneo hecho, {n} puntos, analizando"}
  device_retry: "Escáner desconectado, reintentando"
  nothing_selected: Nada seleccionado todavía
  no_level: "Nada en el nivel {n}"
  list_open: {one: "Lista de elementos, {n} elemento. Escriba para filtrar, Escape para salir", other: "Lista de elementos, {n} elementos. Escriba para filtrar, Escape para salir"}
  list_filter: {one: "Filtro {text}: {n} elemento", other: "Filtro {text}: {n} elementos"}
  list_none: "Ningún elemento coincide con {text}"
  list_empty: La lista de elementos está vacía
  list_closed: Salió de la lista de elementos
  quadrant:
    ahead: Delante
    right: Derecha
    behind: Detrás
    left: Izquierda
  around_item: "{quadrant}: {item}"
  around_empty: "{quadrant}: nada"
  ahead_count: {one: "Delante, {n} cosa", other: "Delante, {n} cosas"}
  ahead_none: Nada delante
  nothing_to_repeat: Nada que repetir
  history: {one: "Historial, {n} mensaje", other: "Historial, {n} mensajes"}
  rate: "Velocidad de voz {n} palabras por minuto"
  rate_saved: "Velocidad de voz {n} palabras por minuto, guardada"
  rate_not_saved: "Velocidad de voz {n} palabras por minuto, no guardada: no se puede escribir su archivo de ajustes"
  help: {one: "Ayuda, {n} tecla", other: "Ayuda, {n} teclas"}
  key_line: "{keyname}: {action}"
  learn_on: "Modo aprendizaje: pulse una tecla para oír qué hace"
  unknown_key: "{keyname}: sin acción. Pulse {help} para la ayuda"
  goodbye: Adiós
  guide_choose: "Elija primero un elemento, por ejemplo una puerta con {keyname}, y pida la guía"
  guide_none: No hay guía que detener
  guide_stopped: Guía detenida
  not_walkable: Solo se puede caminar en una escena simulada
  walked_forward: "Adelante {distance}"
  walked_back: "Atrás {distance}"
  turned_left: {one: "Giro a la izquierda de {n} grado", other: "Giro a la izquierda de {n} grados"}
  turned_right: {one: "Giro a la derecha de {n} grado", other: "Giro a la derecha de {n} grados"}
  bump: "Choque: {what}"
  fall: "Caída: {what}"
  size: "{length} de largo, {width} de ancho, {height} de alto"
  length: "{distance} de largo"
  key:
    enter: Intro
    space: espacio
    escape: Escape
    up: flecha arriba
    down: flecha abajo
    left: flecha izquierda
    right: flecha derecha
    tab: Tabulador
    backspace: retroceso
    plus: más
    minus: menos
    question: signo de interrogación
    shift: "Mayúsculas {keyname}"
  action:
    scan: escanear de nuevo
    next_hazard: peligro siguiente
    previous_hazard: peligro anterior
    next_door: puerta siguiente
    previous_door: puerta anterior
    next_object: objeto siguiente
    previous_object: objeto anterior
    next_wall: pared siguiente
    previous_wall: pared anterior
    next_window: ventana siguiente
    previous_window: ventana anterior
    level_1: siguiente desnivel o escalera
    level_2: siguiente escalón o rampa
    level_3: siguiente obstáculo bajo o saliente
    level_4: siguiente puerta o ventana
    level_5: pared siguiente, por nivel
    level_6: objeto siguiente, por nivel
    elements_list: lista de todo, escriba para filtrar
    details: detalles del elemento actual
    around_me: a mi alrededor, una cosa en cada dirección
    ahead: hasta cinco cosas delante, la más cercana primero
    repeat: repetir el último mensaje
    history: leer los últimos mensajes
    stop_speech: callar
    faster: voz más rápida
    slower: voz más lenta
    help: esta ayuda
    learn: modo aprendizaje, decir qué hace la siguiente tecla
    step_forward: un paso adelante
    step_back: un paso atrás
    turn_left: girar a la izquierda
    turn_right: girar a la derecha
    guide: guiarme al elemento actual
    stop_guidance: detener la guía
    continuous: modo continuo sí o no
    quit: salir
  part:
    wall: pared
    door: puerta
    window: ventana
    stairs: escalera
    step: escalón
    ramp: rampa
    drop_off: desnivel
    cable: cable
    ceiling: techo
    floor: suelo
    chair: silla
    table: mesa
    desk: escritorio
    sofa: sofá
    cupboard: armario
    shelf: estantería
    bin: papelera
    lamp: lámpara
    person: persona
    pole: poste
    bench: banco
    box: caja
    bag: bolsa
    bed: cama
    nightstand: mesita de noche
    shoes: zapatos
    sign: letrero
    wardrobe: ropero
    unknown: algo

# Guía de ruta (app/routes): tramos con giros y distancias, y luego el elemento.
route:
  join: ". "
  route_to: "Ruta hacia {what}, {distance}"
  turn:
    clock: "Gira {direction}"
    sides: "Gira {direction}"
    degrees: "Gira {direction}"
  then_turn:
    clock: "luego gira {direction}"
    sides: "luego gira {direction}"
    degrees: "luego gira {direction}"
  turn_around: Da la vuelta
  then_turn_around: luego da la vuelta
  walk_first: "Camina {distance}"
  walk: "camina {distance}"
  then_walk: "luego camina {distance}"
  then_target: "luego {what} a {distance}, {direction}"
  arrived: "Has llegado: {what} a {distance}, {direction}"
  arrived_plain: Has llegado
  target: el destino
  off_route: Fuera de la ruta
  warn_unknown: "Atención: la ruta cruza suelo sin explorar"
  warn_hazard: "Atención: la ruta cruza un peligro"
  warn_narrow: "Atención: paso estrecho"
  no_route: No hay ruta

# El canal háptico (app/haptics): se dice una vez cuando el medio elegido no funciona.
haptics:
  evdev_missing: "La respuesta de fuerza necesita el paquete python-evdev; las señales hápticas se registran"
  no_device: "No hay ningún dispositivo de respuesta de fuerza; las señales hápticas se registran"
  no_aplay: "Falta el programa aplay; el sonido háptico solo se guarda en un archivo"

# `guidedog analyze`: el resumen en texto de un escaneo.
analyze:
  floor: "Suelo ({kind}): el escáner está a {distance} por encima"
  ceiling: "Techo a {distance} sobre el suelo"
  timing: "{points} puntos, {downsampled} tras reducir, analizados en {ms} milisegundos"
  kind: {floor: suelo plano, ramp: una rampa, ground: terreno exterior}

# Las escenas incluidas (scenes/<nombre>.yaml): su nombre y su descripción en español, dichos al
# cargar la escena. Una escena que falta aquí se dice con las palabras de su propio archivo.
scenes:
  corridor_doors:
    name: pasillo con puertas
    description: >-
      Un pasillo de 12 metros de largo y 2 metros de ancho. Hay puertas a ambos lados: la
      primera a la derecha está abierta, la de enfrente cerrada, y hay dos más adelante. Una
      persona está de pie delante.
  living_room:
    name: salón
    description: >-
      Un salón de 6 por 5 metros: un sofá junto a la pared izquierda, una mesa baja delante de
      él, una lámpara en la esquina y un cable en el suelo delante a la derecha. Una ventana
      delante.
  office:
    name: oficina desordenada
    description: >-
      Una oficina de 8 por 6 metros con dos escritorios y sus sillas, una estantería y un
      armario junto a las paredes, papeleras, una caja en el suelo y un compañero de pie junto
      a la puerta.
  outdoor_kerb:
    name: acera con bordillo
    description: >-
      Al aire libre, en una acera. Delante, a 2 metros y medio, un bordillo baja 15 centímetros
      hasta la calzada; una rampa baja a la izquierda. Un poste y un banco están en la acera.
  seminar_room:
    name: sala de seminarios
    description: >-
      Una sala de seminarios de 7 por 5 metros con una mesa y sillas en el centro, un armario
      en una esquina, una puerta cerrada delante a la derecha y una puerta abierta detrás a la
      izquierda, dos ventanas.
  stairs_up:
    name: escaleras que suben
    description: >-
      Un vestíbulo de 7 por 5 metros. Unas escaleras de seis escalones suben delante a la
      derecha, a partir de 2 metros y medio; un banco está junto a la pared izquierda.
  stairwell_down:
    name: escaleras que bajan
    description: >-
      Un rellano de 8 por 4 metros. Delante, a 2 metros, un tramo de cinco escalones baja; el
      resto del rellano está despejado, con una papelera junto a la pared izquierda.
  table_edge:
    name: borde de la mesa
    description: >-
      Parte de una habitación, como la nube A del artículo: el escáner está en el borde
      delantero de una mesa, así que el suelo detrás de ella queda oculto. Una silla delante,
      una estantería junto a la pared derecha y una puerta delante a la izquierda.
  two_rooms:
    name: dos habitaciones y un paso
    description: >-
      Dos habitaciones una al lado de la otra, de 10 por 5 metros en total, unidas por un paso
      en la pared que las separa, a 4 metros delante. Una mesa en la habitación del fondo y una
      silla en esta.

# Caminar en una escena simulada (app/console).
walking:
  stop: Alto
  obstacle: Obstáculo
  obstacle_ahead: "{what} delante, {distance}"
  floor_unseen: No veo el suelo delante
  step_refused: "No veo el suelo delante; no se da el paso"
  bump_at: "Choque: {what}, a {height}"
  blocked: "Bloqueado: {what}"
  blocked_by: "Bloqueado por {what}"
  blocked_then: "{blocked}; {then}"
  a_part: {wall: una pared, door: una puerta, window: una ventana, stairs: una escalera,
           step: un escalón, ramp: una rampa, drop_off: un desnivel, cable: un cable,
           ceiling: el techo, floor: el suelo, chair: una silla, table: una mesa,
           desk: un escritorio, sofa: un sofá, cupboard: un armario, shelf: una estantería,
           bin: una papelera, lamp: una lámpara, person: una persona, pole: un poste,
           bench: un banco, box: una caja, bag: una bolsa,
           bed: una cama, nightstand: una mesita de noche, shoes: unos zapatos,
           sign: un letrero, wardrobe: un ropero, unknown: algo}
  cane_intro: "No veo el suelo a menos de {distance}; compruébelo con el bastón"
  cane_floor: "Bastón: suelo"
  cane_found: "Alto. El bastón encuentra {what}"
  cane: {step_down: un escalón hacia abajo, stairs_down: una escalera hacia abajo,
         drop: un desnivel, step_up: un escalón hacia arriba,
         stairs_up: una escalera hacia arriba, obstacle: un obstáculo}

# Navegar como NVDA y Orca (app/console).
browsing:
  top: Principio
  bottom: Final
  no_next:
    hazard: No hay más peligros
    door: No hay más puertas
    window: No hay más ventanas
    wall: No hay más paredes
    object: No hay más objetos
    item: No hay más elementos en este nivel
  no_previous:
    hazard: No hay peligros anteriores
    door: No hay puertas anteriores
    window: No hay ventanas anteriores
    wall: No hay paredes anteriores
    object: No hay objetos anteriores
    item: No hay elementos anteriores en este nivel
  learn_off: Modo aprendizaje desactivado
  history_line: "{text}, {index} de {total}"
  history_top: Mensaje más antiguo
  history_end: Mensaje más reciente
  list_type: {one: "{type}: {n} elemento", other: "{type}: {n} elementos"}
  types:
    all: Todo
    hazard: Peligros
    door: Puertas
    window: Ventanas
    wall: Paredes
    object: Objetos
  action:
    previous_level_1: caída o escalera anterior
    previous_level_2: escalón o rampa anterior
    previous_level_3: obstáculo bajo o saliente anterior
    previous_level_4: puerta o ventana anterior
    previous_level_5: pared anterior, por nivel
    previous_level_6: objeto anterior, por nivel
    history_forward: siguiente línea del historial

# Un escaneo como flujo: un aviso temprano corregido por el escaneo completo, dicho una vez.
stream:
  gone: "Corrección: {item}: al final no está"
  not_urgent: "Corrección: {item}: no es urgente"

# Continuous mode (app/console/continuous.py): only what changed is said.
continuous:
  "on": "Modo continuo activado: los escaneos se repiten mientras camina; solo se dicen los cambios"
  "off": Modo continuo desactivado
  new: "Nuevo: {what}"
  gone: "Ya no está: {what}"
  moved: "{what}, ahora {distance}, {direction}"
