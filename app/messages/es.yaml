# Catálogo de mensajes en español. Véase en.yaml: mismas claves, mismos marcadores.
language: Español

separator: ", "
list_position: "{n} de {total}"

centimetres: {one: "{n} centímetro", other: "{n} centímetros"}
metres: {one: "{n} metro", other: "{n} metros"}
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
  overhang: Obstáculo a la altura de la cabeza
stair_count: {one: "{n} escalón", other: "{n} escalones"}
height: "{distance} de alto"
depth: "{distance} de profundidad"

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
  unknown: Objeto

wall: Pared
door:
  open: Puerta abierta
  closed: Puerta cerrada
  unknown: Puerta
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
