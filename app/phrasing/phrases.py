"""Turn scene-model items into short spoken phrases, from a message catalogue.

Pure logic: no speech backend, no UI, no hardware. Every word comes from
``app/messages/<language>.yaml``; this module only rounds numbers, picks plural forms and
orders the parts: the hazard or thing first, then the distance, then the direction
("Step down, 1 metre, 12 o'clock").

One rounding rule for every length said (:func:`centimetres`): to the centimetre under 30
centimetres, to 10 centimetres from there; a distance of a metre or more is then said in half
metres (up to 10 metres) and a size (height, depth, width, length) to 10 centimetres
("1 metre 40 centimetres high").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml

from app.errors import ConfigError
from app.vocabulary import (
    AHEAD_HALF_ANGLE_DEG,
    DOOR_STATES,
    HAZARD_KINDS,
    HAZARD_TYPES,
    OBJECT_CLASSES,
)

MESSAGES_DIR = Path(str(resources.files("app").joinpath("messages")))
"""The catalogues, inside the installed package."""
LANGUAGES = ("en", "es", "nb")
SUMMARY_KINDS = ("hazards", "walls", "doors", "windows", "objects")
LOW_OBSTACLE_CLASSES = ("cable", *OBJECT_CLASSES)
"""What a low obstacle can be (its ``object_class``): each has its own word ("Cable", "Low
box"); any other is a "Low obstacle"."""
FINE_CM = 30
"""Lengths under this many centimetres are said to the centimetre; longer ones to 10."""
BRIEF_WHOLE_M = 2.0
"""In a hazard's first callout (:meth:`Phraser.hazard_brief`), a distance beyond this is said
in whole metres, rounded down."""

Direction = Literal["clock", "sides", "degrees"]
Units = Literal["metres", "steps"]


def load_catalogue(language: str, messages_dir: Path = MESSAGES_DIR) -> dict[str, Any]:
    """Read the message catalogue of one language.

    Args:
        language: ``en``, ``es`` or ``nb``.
        messages_dir: the folder holding ``<language>.yaml``.

    Returns:
        The catalogue as a nested mapping.

    Raises:
        ConfigError: the language is unknown or its catalogue is missing or not a mapping.
    """
    if language not in LANGUAGES:
        raise ConfigError(f"speech.language = {language!r}: expected one of "
                          + ", ".join(LANGUAGES))
    path = messages_dir / f"{language}.yaml"
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read the message catalogue ({exc})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of message keys")
    return data


def centimetres(metres: float) -> int:
    """A length in whole centimetres as it is said: to the centimetre under 30 centimetres
    (at least 1), to 10 centimetres from 30 on: 0.149 -> 15, 0.012 -> 1, 0.74 -> 70.

    Args:
        metres: the length (its sign is ignored).

    Returns:
        The centimetres to say.
    """
    cm = abs(float(metres)) * 100
    if _round(cm) < FINE_CM:
        return max(1, _round(cm))
    return _round(cm / 10) * 10


def clock_hour(bearing_deg: float) -> int:
    """The clock-face hour of a bearing: 0 is 12 o'clock, -90 (right) 3, +90 (left) 9.

    Args:
        bearing_deg: degrees from ahead, positive to the left.

    Returns:
        1 to 12.
    """
    hour = _round(-bearing_deg / 30.0) % 12
    return 12 if hour == 0 else hour


def _bearing_of(point: Sequence[float]) -> float:
    return math.degrees(math.atan2(point[1], point[0]))


class Phraser:
    """Phrases for hazards, objects, walls, doors, windows, summaries and errors.

    Items are plain dicts as in the scene model (``scene-model.md``). When an item has no
    ``distance`` or ``bearing_deg``, they are worked out from its ``position`` (hazards) or
    ``center`` (everything else), taking the user at the origin facing +x.
    """

    def __init__(self, language: str = "en", direction: Direction = "clock",
                 units: Units = "metres", step_length_m: float = 0.7,
                 messages_dir: Path = MESSAGES_DIR) -> None:
        """Load the catalogue and keep the settings.

        Args:
            language: ``en``, ``es`` or ``nb``.
            direction: ``clock``, ``sides`` or ``degrees``.
            units: ``metres`` or ``steps``.
            step_length_m: the length of one step, for ``units="steps"``.
            messages_dir: the folder of catalogues.

        Raises:
            ConfigError: a setting is not one of the allowed values.
        """
        if direction not in ("clock", "sides", "degrees"):
            raise ConfigError(f"speech.direction = {direction!r}: expected clock, sides or "
                              "degrees")
        if units not in ("metres", "steps"):
            raise ConfigError(f"speech.units = {units!r}: expected metres or steps")
        if not step_length_m > 0:
            raise ConfigError(f"speech.step_length_m = {step_length_m!r}: expected a value > 0")
        self.language = language
        self.direction_style = direction
        self.units = units
        self.step_length_m = step_length_m
        self._cat = load_catalogue(language, messages_dir)

    @classmethod
    def from_config(cls, speech: Any) -> Phraser:
        """A Phraser with the settings of a :class:`app.config.SpeechConfig`."""
        return cls(speech.language, speech.direction, speech.units, speech.step_length_m)

    # -- catalogue access --------------------------------------------------------------

    def message(self, key: str, n: float | None = None, **values: Any) -> str:
        """One catalogue entry, filled in.

        Args:
            key: a dotted key, e.g. ``"error.no_floor"``.
            n: the number that picks the plural form (and fills ``{n}``), if the entry has one.
            **values: the other placeholders.

        Returns:
            The text.

        Raises:
            KeyError: the catalogue has no such entry (a bug: the catalogues are tested).
        """
        node: Any = self._cat
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                raise KeyError(f"{self.language}: no message {key!r}")
            node = node[part]
        if isinstance(node, Mapping):
            node = node["one" if n == 1 else "other"]
        if n is not None:
            values["n"] = _number(n)
        return str(node).format(**values)

    def _join(self, parts: Sequence[str]) -> str:
        return self._cat["separator"].join(p for p in parts if p)

    def join(self, parts: Sequence[str]) -> str:
        """The non-empty parts joined with the catalogue's ``separator`` (", ")."""
        return self._join(parts)

    # -- numbers -----------------------------------------------------------------------

    def distance(self, metres: float, units: Units | None = None) -> str:
        """A distance rounded for speech, units spelled out.

        Under 1 m in centimetres as :func:`centimetres` rounds them ("15 centimetres", "40
        centimetres"); up to 10 m in half metres ("2 and a half metres"); then whole metres.
        With ``units="steps"``, whole steps.

        Args:
            metres: the distance.
            units: ``metres`` or ``steps``; default the Phraser's setting.

        Returns:
            The phrase.
        """
        metres = max(0.0, float(metres))
        if (units or self.units) == "steps":
            steps = max(1, _round(metres / self.step_length_m))
            return self.message("steps", steps)
        if centimetres(metres) < 100:
            return self.message("centimetres", centimetres(metres))
        if metres < 9.75:
            halves = _round(metres * 2)
            whole, half = divmod(halves, 2)
            if half:
                return self.message("metres_and_a_half", whole)
            return self.message("metres", whole)
        return self.message("metres", _round(metres))

    def direction(self, bearing_deg: float) -> str:
        """A bearing as a clock hour, a side or degrees (``direction`` setting).

        Args:
            bearing_deg: degrees from ahead, positive to the left.

        Returns:
            The phrase, e.g. "3 o'clock" for -90.
        """
        b = (float(bearing_deg) + 180.0) % 360.0 - 180.0
        if self.direction_style == "clock":
            return self.message("clock", clock_hour(b))
        if self.direction_style == "sides":
            if abs(b) <= AHEAD_HALF_ANGLE_DEG:
                return self.message("ahead")
            if abs(b) >= 135:
                return self.message("behind")
            return self.message("left" if b > 0 else "right")
        deg = _round(abs(b) / 5) * 5
        if deg == 0:
            return self.message("ahead")
        if deg == 180:
            return self.message("behind")
        return self.message("degrees_left" if b > 0 else "degrees_right", deg)

    def position(self, index: int, total: int) -> str:
        """Where an item is in a list: "3 of 7" (``index`` counts from 1)."""
        return self.message("list_position", n=index, total=total)

    # -- items -------------------------------------------------------------------------

    def brief_distance(self, metres: float) -> str:
        """A distance for a first callout: as :meth:`distance`, but beyond
        :data:`BRIEF_WHOLE_M` in whole metres rounded down (never said farther than it is):
        "2 metres" for 2.6 metres; in steps as :meth:`distance`."""
        metres = max(0.0, float(metres))
        if self.units == "steps" or metres <= BRIEF_WHOLE_M:
            return self.distance(metres)
        return self.message("metres", math.floor(metres + 1e-9))

    def _where(self, item: Mapping[str, Any], brief: bool = False) -> list[str]:
        distance = item.get("distance")
        bearing = item.get("bearing_deg")
        point = item.get("position") or item.get("center")
        if (distance is None or bearing is None) and point is not None:
            if distance is None:
                distance = math.hypot(point[0], point[1])
            if bearing is None:
                bearing = _bearing_of(point)
        parts = []
        if distance is not None:
            parts.append(self.brief_distance(distance) if brief else self.distance(distance))
        if bearing is not None:
            parts.append(self.direction(bearing))
        return parts

    def _finish(self, parts: list[str], index: int | None, total: int | None) -> str:
        if index is not None and total is not None:
            parts.append(self.position(index, total))
        return self._join(parts)

    def hazard(self, item: Mapping[str, Any], index: int | None = None,
               total: int | None = None) -> str:
        """A hazard, hazard word first: "Stairs down, 2 metres, 12 o'clock, 5 steps".

        Args:
            item: a scene-model hazard (``type``, ``distance``/``position``, ``bearing_deg``,
                optionally ``steps`` for stairs).
            index: position in a list, from 1, with ``total``.
            total: the list's length.

        Returns:
            The phrase.
        """
        kind = item.get("type", "")
        parts = [self.hazard_word(item), *self._where(item)]
        steps = item.get("steps")
        if kind.startswith("stairs") and isinstance(steps, int) and steps > 0:
            parts.append(self.message("stair_count", steps))
        gradient = item.get("gradient_percent")
        if kind.startswith("ramp") and isinstance(gradient, int | float) and gradient > 0:
            parts.append(self.message("gradient", n=int(round(gradient))))
        return self._finish(parts, index, total)

    def hazard_brief(self, item: Mapping[str, Any]) -> str:
        """A hazard's first callout, short so that a key pressed meanwhile is soon answered:
        the hazard word, the distance (:meth:`brief_distance`) and the direction, nothing
        more ("Stairs up, 2 metres, 12 o'clock"); the stair count and the slope are in
        :meth:`hazard` and :meth:`details` (the Enter key)."""
        return self._join([self.hazard_word(item), *self._where(item, brief=True)])

    def hazard_word(self, item: Mapping[str, Any]) -> str:
        """The word a hazard starts with: its type ("Step down"), or for a low obstacle what
        it is when the model says (``object_class``): "Cable", "Low box"; an unknown type is a
        low obstacle."""
        kind = item.get("type", "")
        if kind not in HAZARD_TYPES:
            kind = "low_obstacle"
        what = item.get("object_class")
        if kind == "low_obstacle" and what in LOW_OBSTACLE_CLASSES and what != "unknown":
            return self.message(f"low_obstacle.{what}")
        if kind == "drop_off" and item.get("unknown_floor"):
            return self.message("hazard.unknown_floor")     # no evidence of a drop
        if kind in ("step_up", "step_down") and item.get("kerb"):
            return self.message(f"hazard.kerb_{kind[5:]}")
        return self.message(HAZARD_KINDS[kind].phrase_key)

    def object(self, item: Mapping[str, Any], index: int | None = None,
               total: int | None = None) -> str:
        """An object: "Chair, 1 and a half metres, 2 o'clock"."""
        cls = item.get("class", "unknown")
        word = self.message(f"object.{cls if cls in OBJECT_CLASSES else 'unknown'}")
        return self._finish([word, *self._where(item)], index, total)

    def wall(self, item: Mapping[str, Any], index: int | None = None,
             total: int | None = None) -> str:
        """A wall: "Wall, 2 metres, 3 o'clock"."""
        return self._finish([self.message("wall"), *self._where(item)], index, total)

    def door(self, item: Mapping[str, Any], index: int | None = None,
             total: int | None = None) -> str:
        """A door with its state: "Open door, 4 metres, 10 o'clock"; a gap the analysis could
        not see into (``possible``) is "Possibly a door"."""
        return self._finish([self._door_word(item), *self._where(item)], index, total)

    def _door_word(self, item: Mapping[str, Any]) -> str:
        if item.get("possible"):
            return self.message("door.possible")
        state = item.get("state", "unknown")
        return self.message(f"door.{state if state in DOOR_STATES else 'unknown'}")

    def window(self, item: Mapping[str, Any], index: int | None = None,
               total: int | None = None) -> str:
        """A window: "Window, 3 metres, 9 o'clock"."""
        return self._finish([self.message("window"), *self._where(item)], index, total)

    def kind_of(self, item: Mapping[str, Any]) -> str:
        """Which kind of thing an item is: hazard, object, wall, door or window.

        Uses ``kind`` when given, else the ``type`` / ``class`` / ``state`` keys and the id
        prefix (``wall-1``, ``door-2``, ...).
        """
        kind = item.get("kind")
        if kind in ("hazard", "object", "wall", "door", "window"):
            return str(kind)
        if item.get("type") in HAZARD_TYPES:
            return "hazard"
        if "class" in item:
            return "object"
        prefix = str(item.get("id", "")).split("-")[0]
        if prefix in ("hazard", "object", "wall", "door", "window"):
            return prefix
        if "sill_height" in item:
            return "window"
        if "state" in item:
            return "door"
        return "object"

    def label(self, item: Mapping[str, Any]) -> str:
        """The word for an item alone, without distance or direction: "Open door", "Chair"."""
        kind = self.kind_of(item)
        if kind == "hazard":
            return self.hazard_word(item)
        if kind == "object":
            cls = item.get("class", "unknown")
            return self.message(f"object.{cls if cls in OBJECT_CLASSES else 'unknown'}")
        if kind == "door":
            return self._door_word(item)
        return self.message(kind)

    def item(self, item: Mapping[str, Any], index: int | None = None,
             total: int | None = None) -> str:
        """Any item, by its kind (see :meth:`kind_of`)."""
        return getattr(self, self.kind_of(item))(item, index, total)

    def details(self, item: Mapping[str, Any]) -> str:
        """The item's phrase and its size: height of a step, width of a door, sill height; for
        an overhang how high above the floor it is.

        Args:
            item: any scene-model item.

        Returns:
            The longer phrase (for the Enter key).
        """
        parts = [self.item(item)]
        kind = self.kind_of(item)
        height = item.get("height")
        if kind == "hazard" and isinstance(height, int | float) and height:
            key = ("above_floor" if item.get("type") == "overhang" else
                   "depth" if height < 0 else "height")
            parts.append(self.message(key, distance=self.size(height)))
        if kind in ("door", "window") and isinstance(item.get("width"), int | float):
            parts.append(self.message("width", distance=self.size(item["width"])))
        if kind == "window" and isinstance(item.get("sill_height"), int | float):
            parts.append(self.message("sill", distance=self.size(item["sill_height"])))
        return self._join(parts)

    def size(self, metres: float) -> str:
        """A height, depth, width or length, never in steps, rounded by :func:`centimetres`:
        "15 centimetres", "70 centimetres", "1 metre", "2 metres 10 centimetres".

        Args:
            metres: the size (its sign is ignored: say "deep" or "high" around it).

        Returns:
            The phrase.
        """
        cm = centimetres(metres)
        if cm < 100:
            return self.message("centimetres", cm)
        whole, rest = divmod(cm, 100)
        if rest == 0:
            return self.message("metres", whole)
        return self.message("metres_and_centimetres", whole, cm=rest)

    # -- scenes ------------------------------------------------------------------------

    def scene_name(self, stem: str, name: str) -> str:
        """A scene's name in the catalogue's language: ``scenes.<stem>.name`` when the
        catalogue translates the scene (the file ``scenes/<stem>.yaml``), else ``name`` (the
        scene file's own words)."""
        return self._scene_text(stem, "name", name)

    def scene_description(self, stem: str, description: str) -> str:
        """A scene's description in the catalogue's language (as :meth:`scene_name`)."""
        return self._scene_text(stem, "description", description)

    def scene_intro(self, stem: str, name: str, description: str = "") -> str:
        """What is said when a scene is loaded: "Simulated scene: living room. A living room 6
        by 5 metres: ...", in the catalogue's language when it translates the scene.

        Args:
            stem: the scene file's name without ``.yaml`` (``living_room``).
            name: the scene file's ``name``.
            description: the scene file's ``description`` ("" says the name only).

        Returns:
            The line to say.
        """
        head = self.message("console.source.scene", name=self.scene_name(stem, name))
        text = " ".join(self.scene_description(stem, description).split())
        return self.message("console.join").join([head, text]) if text else head

    def _scene_text(self, stem: str, field: str, given: str) -> str:
        scenes = self._cat.get("scenes")
        entry = scenes.get(stem) if isinstance(scenes, Mapping) else None
        text = entry.get(field) if isinstance(entry, Mapping) else None
        return str(text) if text else given

    # -- summaries and errors ----------------------------------------------------------

    def scan_summary(self, counts: Mapping[str, int]) -> str:
        """ "Scan done: 2 hazards, 4 walls, 2 doors, 6 objects" (windows only when any).

        Args:
            counts: numbers per kind (``hazards``, ``walls``, ``doors``, ``windows``,
                ``objects``); a scene model's lists may be passed as ``len`` of each.

        Returns:
            The phrase.
        """
        parts = [self.message(f"count.{kind}", int(counts.get(kind, 0)))
                 for kind in SUMMARY_KINDS if kind != "windows" or counts.get(kind)]
        return self.message("scan_done", parts=self._join(parts))

    def model_summary(self, model: Mapping[str, Any]) -> str:
        """:meth:`scan_summary` of a scene model, or "No floor found" when it has none."""
        if model.get("floor") is None:
            return self.error("no_floor")
        return self.scan_summary({k: len(model.get(k) or ()) for k in SUMMARY_KINDS})

    def error(self, code: str) -> str:
        """An error or empty result, e.g. ``error("no_floor")`` -> "No floor found"."""
        return self.message(f"error.{code}")


def _round(x: float) -> int:
    """Round half up (Python's ``round`` rounds half to even: 2.5 -> 2)."""
    return math.floor(x + 0.5)


def _number(n: float) -> str:
    return str(int(n)) if float(n).is_integer() else f"{n:g}"
