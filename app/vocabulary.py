"""The words of the scene model: hazard kinds, object classes, severities, "ahead", "urgent".

One table each, below the engine, so that the detectors that emit these words, the phrasing
that says them, the console that browses them and the evaluation that scores them all read
the same facts. The scene-model schema (``docs/contracts/scene-model.schema.json``) is the
contract: its enums list the hazard types, severities, door states, floor kinds and plane
roles, and ``tests/test_vocabulary.py`` checks that these tables match it, that every
catalogue in ``app/messages/`` has a phrase for every word, and that the modules that use them
agree. Adding a hazard kind is one row of :data:`HAZARD_KINDS` (a snake_case name, which the
schema allows beside its listed ones) and one phrase per catalogue.

The ``TypedDict`` s at the end give the shape of the model's items (``scene-model.md``), for
the signatures of the code that builds and reads them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, NotRequired, TypedDict

HazardType = Literal["step_up", "step_down", "stairs_up", "stairs_down", "drop_off", "ramp_up",
                     "ramp_down", "low_obstacle", "overhang"]
"""The hazard types the detectors emit: the schema's enum, in its order."""

Family = Literal["down", "up", "ramp", "low_obstacle", "overhang"]
"""What evaluation counts as the same hazard: a step down found where the truth has stairs
down is a hit (both are ``down``)."""


@dataclass(frozen=True)
class HazardKind:
    """Everything the code knows of one hazard type.

    Attributes:
        type: the model's ``type``.
        danger: how dangerous it is before nearness, 1 to 3 (a missed drop is the worst error
            there is); the base of its severity (``understanding.hazards.severity``) and of the
            order of hazards with the same severity.
        family: see :data:`Family`.
        level: the console's number key that browses it (1 drops and stairs, 2 steps and
            ramps, 3 low obstacles and overhangs).
        drop: whether it can drop the user (a missed one is reported apart by ``evaluate``,
            and near and ahead it is urgent).
    """

    type: HazardType
    danger: int
    family: Family
    level: int
    drop: bool

    @property
    def phrase_key(self) -> str:
        """The message-catalogue key of its word, e.g. ``hazard.step_down``."""
        return f"hazard.{self.type}"


HAZARD_KINDS: dict[str, HazardKind] = {k.type: k for k in (
    HazardKind("step_up", danger=2, family="up", level=2, drop=False),
    HazardKind("step_down", danger=2, family="down", level=2, drop=True),
    HazardKind("stairs_up", danger=2, family="up", level=1, drop=False),
    HazardKind("stairs_down", danger=3, family="down", level=1, drop=True),
    HazardKind("drop_off", danger=3, family="down", level=1, drop=True),
    HazardKind("ramp_up", danger=1, family="ramp", level=2, drop=False),
    HazardKind("ramp_down", danger=1, family="ramp", level=2, drop=False),
    HazardKind("low_obstacle", danger=2, family="low_obstacle", level=3, drop=False),
    HazardKind("overhang", danger=2, family="overhang", level=3, drop=False),
)}
"""The hazard kinds, in the schema's order."""

HAZARD_TYPES: tuple[str, ...] = tuple(HAZARD_KINDS)
DANGER: dict[str, int] = {t: k.danger for t, k in HAZARD_KINDS.items()}
FAMILY: dict[str, str] = {t: k.family for t, k in HAZARD_KINDS.items()}
DROPS: tuple[str, ...] = tuple(t for t, k in HAZARD_KINDS.items() if k.drop)
HAZARD_LEVELS: tuple[int, ...] = (1, 2, 3)
"""The console's number keys that browse hazards; 4 to 6 browse openings, walls, objects."""


def hazard_types_at(level: int) -> tuple[str, ...]:
    """The hazard types a number key browses, in the schema's order (none for 4 to 6)."""
    return tuple(t for t, k in HAZARD_KINDS.items() if k.level == level)


ObjectClass = Literal["chair", "table", "desk", "sofa", "cupboard", "shelf", "bin", "lamp",
                      "person", "pole", "bench", "box", "bed", "wardrobe", "nightstand",
                      "sign", "unknown"]
"""The classes the object detector gives (``scene-model.md`` lists the first twelve; the
schema allows any string): each a class of the simulator's scenes, or ``unknown``."""

OBJECT_CLASSES: tuple[str, ...] = ("chair", "table", "desk", "sofa", "cupboard", "shelf", "bin",
                                   "lamp", "person", "pole", "bench", "box", "bed", "wardrobe",
                                   "nightstand", "sign", "unknown")
"""The object classes, each with a phrase ``object.<class>`` in every catalogue."""

Severity = Literal["urgent", "warning", "info"]
SEVERITIES: tuple[str, ...] = ("urgent", "warning", "info")
"""Most urgent first: the order hazards are listed and said in."""
SEVERITY_RANK: dict[str, int] = {s: k for k, s in enumerate(SEVERITIES)}

DoorState = Literal["open", "closed", "unknown"]
DOOR_STATES: tuple[str, ...] = ("open", "closed", "unknown")
FLOOR_KINDS: tuple[str, ...] = ("floor", "ramp", "ground")
PLANE_ROLES: tuple[str, ...] = ("floor", "ceiling", "wall", "other")

AHEAD_HALF_ANGLE_DEG = 45.0
"""A thing is *ahead* when its bearing is within this many degrees of straight on.

45 degrees makes "ahead" the front quarter of the clock face, 10:30 to 1:30: the quadrant that
"around me", the "sides" direction style and the ``a`` key's list call ahead, and the cone in
which a hazard's severity rises (a step down 1 metre away at 2 o'clock, 60 degrees, is beside
the user, not in their path). The console's warnings after a step used 60 degrees; the
detector's severity used 45, and that is the value kept here, so the scene model, which is
what ``evaluate`` scores, does not change.
"""

URGENT_WITHIN_M = 2.0
"""A hazard ahead nearer than this many metres is *urgent* when it can drop the user (and a
warning otherwise), and a new hazard ahead this near after a step is warned as urgent: about
two strides, the room a cane's sweep and a stop need at walking pace."""

WARNING_WITHIN_M = 4.0
"""A dangerous hazard ahead up to this many metres away is still a warning."""

URGENT_ON_THE_WAY_M = 1.0
"""While the user walks, any hazard on their way nearer than this is urgent, whatever its kind
(a drop already is within :data:`URGENT_WITHIN_M`): one step away, too near to go round
without stopping (issue "walking safely": urgent within 1 metre, drops within 2)."""


def is_ahead(bearing_deg: float) -> bool:
    """Whether a bearing (degrees, positive left, any turn) is ahead: see
    :data:`AHEAD_HALF_ANGLE_DEG`."""
    b = (float(bearing_deg) + 180.0) % 360.0 - 180.0
    return abs(b) <= AHEAD_HALF_ANGLE_DEG


# -- the shapes of the scene model's items (scene-model.md) --------------------------------

Vec2 = list[float]
Vec3 = list[float]


class Placed(TypedDict):
    """Where an item is: floor distance (metres) and bearing (degrees, positive left)."""

    distance: float
    bearing_deg: float


class FloorModel(TypedDict):
    """The ``floor`` of the model: the plane the user stands on."""

    normal_sensor: Vec3
    offset_sensor: float
    kind: str
    points: int
    plane: NotRequired[str]


class PlaneItem(TypedDict):
    """One of ``planes``."""

    id: str
    role: str
    normal_sensor: Vec3
    offset_sensor: float
    points: int


class WallItem(Placed):
    """One of ``walls``: a floor-plan segment."""

    id: str
    start: Vec2
    end: Vec2
    length: NotRequired[float]
    plane: NotRequired[str]


class DoorItem(Placed):
    """One of ``doors``."""

    id: str
    wall: str | None
    center: Vec2
    width: float
    state: DoorState


class WindowItem(Placed):
    """One of ``windows``."""

    id: str
    wall: str | None
    center: Vec2
    width: float
    sill_height: float


class HazardItem(Placed):
    """One of ``hazards``; ``id`` is given once they are sorted, the rest are extras."""

    id: NotRequired[str]
    type: str
    position: Vec2
    region: list[Vec2]
    height: float
    severity: Severity
    steps: NotRequired[int]
    rise: NotRequired[float]
    below: NotRequired[float]
    slope_deg: NotRequired[float]
    possible: NotRequired[bool]
    evidence: NotRequired[str]
    unknown_floor: NotRequired[bool]
    kerb: NotRequired[bool]
    object_class: NotRequired[str]


ObjectItem = TypedDict("ObjectItem", {
    "id": NotRequired[str], "class": str, "center": Vec2, "size": Vec3, "yaw_deg": float,
    "confidence": float, "distance": float, "bearing_deg": float})
"""One of ``objects`` (``class`` is a keyword, hence this form)."""


class SceneModel(TypedDict):
    """The scene model ``guidedog.scene-model/1``: what one analysed scan says."""

    schema: str
    source: dict[str, Any]
    frame: str
    sensor_height: float | None
    floor: FloorModel | None
    ceiling: NotRequired[dict[str, Any] | None]
    planes: list[PlaneItem]
    walls: list[WallItem]
    doors: list[DoorItem]
    windows: list[WindowItem]
    hazards: list[HazardItem]
    objects: list[ObjectItem]
    grid: dict[str, Any] | None
    timings_ms: dict[str, float]
    stats: dict[str, Any]
