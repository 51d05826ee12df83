"""Scene files (``scene-format.md``): load, check and describe a physical space.

:func:`load_scene` reads a YAML scene into frozen dataclasses. Every key of the format is
accepted with its meaning and default; an unknown key, a wrong type or impossible geometry
raises :class:`~app.errors.SceneError` with one line naming the file, the key path and what was
expected.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NoReturn, overload

from app.errors import SceneError
from app.yamlfile import parse_yaml, read_yaml, short

#: No number in a scene means anything beyond this (metres, degrees, counts); a room's corners
#: lie within MAX_OUTLINE_M of the origin (the laser's range is 30 metres).
MAX_NUMBER = 1.0e4
MAX_OUTLINE_M = 1000.0

# Default sizes [length, width, height] of each object class, metres.
OBJECT_SIZES: dict[str, tuple[float, float, float]] = {
    "chair": (0.45, 0.45, 0.9),
    "table": (1.4, 0.8, 0.74),
    "desk": (1.2, 0.6, 0.74),
    "sofa": (2.0, 0.9, 0.85),
    "cupboard": (1.0, 0.5, 1.9),
    "shelf": (0.9, 0.35, 1.8),
    "bin": (0.3, 0.3, 0.4),
    "lamp": (0.4, 0.4, 1.6),
    "person": (0.45, 0.28, 1.72),
    "pole": (0.1, 0.1, 3.0),
    "bench": (1.5, 0.4, 0.45),
    "box": (0.4, 0.3, 0.3),
    # additions for generated rooms: furniture and clutter as people have it
    "bed": (2.0, 1.4, 0.55),
    "wardrobe": (1.2, 0.6, 2.0),
    "nightstand": (0.45, 0.4, 0.55),
    "bag": (0.4, 0.25, 0.35),
    "shoes": (0.3, 0.25, 0.1),
    "sign": (0.8, 0.05, 0.4),
}

FLOOR_TYPES = ("stairs_down", "stairs_up", "step", "ramp", "drop_off", "cable")


@dataclass(frozen=True)
class ScannerPose:
    """Where the scanner stands: world ``position`` [x, y], ``height``, ``yaw``, ``tilt``."""

    position: tuple[float, float] = (0.0, 0.0)
    height: float = 0.75
    yaw: float = 0.0
    tilt: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Room:
    """A closed polygon room (counter-clockwise outline)."""

    outline: tuple[tuple[float, float], ...]
    height: float = 2.7
    ceiling: bool = True
    wall_thickness: float = 0.12


@dataclass(frozen=True)
class Opening:
    """A door or a window in wall ``wall``, centred ``at`` metres from the wall's start."""

    type: str
    wall: int
    at: float
    width: float
    height: float = 2.05
    state: str = "closed"
    swing: str = "into"
    sill: float = 0.9
    top: float = 2.1
    angle: float | None = None     # an open door's leaf, degrees from closed (None: 90)
    glass: bool = False            # a glass door leaf: most beams pass it


@dataclass(frozen=True)
class FloorFeature:
    """A feature of the floor: stairs, a step, a ramp, a drop-off or a cable."""

    type: str
    region: tuple[float, float, float, float] | None = None
    direction: float = 0.0
    steps: int = 0
    rise: float = 0.17
    run: float = 0.28
    start: tuple[float, float] | None = None
    width: float = 1.0
    height: float = 0.0
    drop: float = 0.0
    depth: float = 0.0
    from_: tuple[float, float] | None = None
    to: tuple[float, float] | None = None
    diameter: float = 0.015


@dataclass(frozen=True)
class SceneObject:
    """A piece of furniture or a person: ``cls`` at ``position`` with ``size`` and ``yaw``."""

    cls: str
    position: tuple[float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    elevation: float = 0.0         # its underside above the floor (a wall shelf, a sign)


@dataclass(frozen=True)
class ExtraBox:
    """Free geometry: a labelled box."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    label: str = "unknown"


@dataclass(frozen=True)
class Scene:
    """A whole scene, as loaded from its file."""

    name: str
    description: str
    path: str
    scanner: ScannerPose
    ground: float = 30.0
    room: Room | None = None
    openings: tuple[Opening, ...] = ()
    floor: tuple[FloorFeature, ...] = ()
    objects: tuple[SceneObject, ...] = ()
    extra: tuple[ExtraBox, ...] = field(default_factory=tuple)


class _Reader:
    """Typed access to one mapping of a scene file, with errors naming the key path."""

    def __init__(self, path: str, data: Any, where: str, allowed: set[str]) -> None:
        self.path, self.where = path, where
        if not isinstance(data, dict):
            self.fail(f"expected a mapping, found {_show(data)}")
        unknown = sorted(set(map(str, data)) - allowed)
        if unknown:
            raise SceneError(f"{path}: {self._key(unknown[0])}: unknown key; expected one of "
                             + ", ".join(sorted(allowed)))
        self.data = data

    def _key(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, message: str, key: str | None = None) -> NoReturn:
        where = self._key(key) if key else (self.where or "(top)")
        raise SceneError(f"{self.path}: {where}: {message}")

    def has(self, key: str) -> bool:
        return key in self.data

    def number(self, key: str, default: float | None = None, *, lo: float | None = None,
               hi: float | None = None, positive: bool = False) -> float:
        if key not in self.data:
            if default is None:
                self.fail("missing; expected a number", key)
            return float(default)
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or v != v:
            self.fail(f"{_show(v)} is not a number; expected a number", key)
        if not abs(v) <= MAX_NUMBER:        # infinities and 1e300 too
            self.fail(f"{_show(v)} is out of range; expected a finite number within "
                      f"{MAX_NUMBER:g}", key)
        if positive and v <= 0:
            self.fail(f"{v} is not positive; expected a number > 0", key)
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            self.fail(f"{v} is out of range; expected {lo} to {hi}", key)
        return float(v)

    def integer(self, key: str, default: int | None = None, *, lo: int = 0,
                hi: int = 1000) -> int:
        if key not in self.data:
            if default is None:
                self.fail("missing; expected a whole number", key)
            return int(default)
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            self.fail(f"{_show(v)}: expected a whole number from {lo} to {hi}", key)
        return int(v)

    def text(self, key: str, default: str | None = None,
             choices: tuple[str, ...] | None = None) -> str:
        if key not in self.data:
            if default is None:
                self.fail("missing; expected text", key)
            return str(default)
        v = self.data[key]
        if not isinstance(v, str):
            self.fail(f"{_show(v)}: expected text", key)
        if choices and v not in choices:
            self.fail(f"{_show(v)}: expected one of " + ", ".join(choices), key)
        return v

    def boolean(self, key: str, default: bool) -> bool:
        v = self.data.get(key, default)
        if not isinstance(v, bool):
            self.fail(f"{_show(v)}: expected true or false", key)
        return v

    @overload
    def vector(self, key: str, n: Literal[2], default: tuple[float, float] | None = None,
               positive: bool = False) -> tuple[float, float]: ...

    @overload
    def vector(self, key: str, n: Literal[3],
               default: tuple[float, float, float] | None = None,
               positive: bool = False) -> tuple[float, float, float]: ...

    @overload
    def vector(self, key: str, n: int, default: tuple[float, ...] | None = None,
               positive: bool = False) -> tuple[float, ...]: ...

    def vector(self, key: str, n: int, default: tuple[float, ...] | None = None,
               positive: bool = False) -> tuple[float, ...]:
        if key not in self.data:
            if default is None:
                self.fail(f"missing; expected a list of {n} numbers", key)
            return default
        v = self.data[key]
        if not isinstance(v, list) or len(v) != n or not all(
                isinstance(x, int | float) and not isinstance(x, bool)
                and abs(x) <= MAX_NUMBER for x in v):        # not NaN, infinite or 1e300
            self.fail(f"{_show(v)}: expected a list of {n} finite numbers within "
                      f"{MAX_NUMBER:g}", key)
        if positive and any(x <= 0 for x in v):
            self.fail(f"{v}: expected {n} numbers > 0", key)
        return tuple(float(x) for x in v)

    def items(self, key: str) -> list[tuple[str, Any]]:
        v = self.data.get(key, [])
        if v is None:
            return []
        if not isinstance(v, list):
            self.fail(f"{_show(v)}: expected a list", key)
        return [(f"{self._key(key)}[{i}]", item) for i, item in enumerate(v)]


def _show(v: Any) -> str:
    return short(v)


def _region(r: _Reader, key: str = "region") -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = r.vector(key, 4)
    if x1 <= x0 or y1 <= y0:
        r.fail(f"[{x0}, {y0}, {x1}, {y1}] is empty; expected [x0, y0, x1, y1] with x1 > x0 "
               "and y1 > y0", key)
    return (x0, y0, x1, y1)


def _axis_direction(r: _Reader) -> float:
    d = r.number("direction", 0.0)
    if abs(d / 90.0 - round(d / 90.0)) > 1e-9:
        r.fail(f"{d}: a region's direction must be 0, 90, 180 or 270", "direction")
    return d % 360.0


def _polygon_area(pts: tuple[tuple[float, float], ...]) -> float:
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in
                     zip(pts, pts[1:] + pts[:1], strict=True))


def _segments_cross(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float],
                    d: tuple[float, float]) -> bool:
    def orient(p: tuple[float, float], q: tuple[float, float], s: tuple[float, float]) -> float:
        return (q[0] - p[0]) * (s[1] - p[1]) - (q[1] - p[1]) * (s[0] - p[0])
    return (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0)


def _room(path: str, data: Any) -> Room:
    r = _Reader(path, data, "room", {"outline", "height", "ceiling", "wall_thickness"})
    raw = r.data.get("outline")
    if not isinstance(raw, list) or len(raw) < 3:
        r.fail(f"{_show(raw)}: expected a list of at least 3 points [x, y]", "outline")
    pts: list[tuple[float, float]] = []
    for i, p in enumerate(raw):
        if not isinstance(p, list) or len(p) != 2 or not all(
                isinstance(x, int | float) and not isinstance(x, bool)
                and abs(x) <= MAX_OUTLINE_M for x in p):     # not NaN, infinite or 1e300
            r.fail(f"{_show(p)}: expected a point [x, y] in metres, each within "
                   f"{MAX_OUTLINE_M:g}", f"outline[{i}]")
        pts.append((float(p[0]), float(p[1])))
    outline = tuple(pts)
    n = len(outline)
    for i in range(n):
        if math.dist(outline[i], outline[(i + 1) % n]) < 0.05:
            r.fail(f"wall {i} is shorter than 5 centimetres; expected distinct corners",
                   "outline")
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_cross(outline[i], outline[(i + 1) % n], outline[j],
                               outline[(j + 1) % n]):
                r.fail(f"walls {i} and {j} cross; expected a simple polygon", "outline")
    if _polygon_area(outline) <= 0:
        r.fail("the outline is clockwise or has no area; expected corners counter-clockwise",
               "outline")
    height = r.number("height", 2.7, lo=0.5, hi=50)
    thickness = r.number("wall_thickness", 0.12, lo=0.01, hi=2)
    return Room(outline=outline, height=height, ceiling=r.boolean("ceiling", True),
                wall_thickness=thickness)


def _opening(path: str, where: str, data: Any, room: Room | None) -> Opening:
    r = _Reader(path, data, where, {"type", "wall", "at", "width", "height", "state", "swing",
                                    "sill", "top", "angle", "glass"})
    kind = r.text("type", choices=("door", "window"))
    if room is None:
        r.fail("an opening needs a room; expected a room: section")
    n = len(room.outline)
    wall = r.integer("wall", lo=0, hi=n - 1)
    a, b = room.outline[wall], room.outline[(wall + 1) % n]
    length = math.dist(a, b)
    width = r.number("width", 0.9 if kind == "door" else 1.2, positive=True)
    at = r.number("at")
    if at - width / 2 < 0 or at + width / 2 > length:
        r.fail(f"a {width} metre {kind} at {at} does not fit in wall {wall} of "
               f"{length:.2f} metres; expected width/2 <= at <= length - width/2", "at")
    room_h = room.height
    if kind == "door":
        height = r.number("height", 2.05, positive=True)
        if height > room_h:
            r.fail(f"{height} is higher than the room ({room_h}); expected at most {room_h}",
                   "height")
        state = r.text("state", "closed", ("open", "closed"))
        angle = r.number("angle", lo=1.0, hi=180.0) if r.has("angle") else None
        if angle is not None and state != "open":
            r.fail("an angle needs an open door; expected state: open", "angle")
        return Opening(type=kind, wall=wall, at=at, width=width, height=height, state=state,
                       swing=r.text("swing", "into", ("into", "out")), angle=angle,
                       glass=r.boolean("glass", False))
    if r.has("angle") or r.has("glass"):
        r.fail("only a door has an angle or glass; expected a door", "angle" if r.has("angle")
               else "glass")
    sill = r.number("sill", 0.9, lo=0.0, hi=room_h)
    top = r.number("top", min(2.1, room_h - 0.05), lo=0.0, hi=room_h)
    if top <= sill:
        r.fail(f"top {top} is not above sill {sill}; expected top > sill", "top")
    return Opening(type=kind, wall=wall, at=at, width=width, sill=sill, top=top)


def _feature(path: str, where: str, data: Any) -> FloorFeature:
    kind_reader = _Reader(path, data, where, {"type", "region", "direction", "steps", "rise",
                                              "run", "start", "width", "height", "drop",
                                              "depth", "from", "to", "diameter"})
    kind = kind_reader.text("type", choices=FLOOR_TYPES)
    keys = {"stairs_down": {"region", "direction", "steps", "rise", "run"},
            "stairs_up": {"start", "width", "direction", "steps", "rise", "run"},
            "step": {"region", "height"},
            "ramp": {"region", "direction", "drop"},
            "drop_off": {"region", "depth"},
            "cable": {"from", "to", "diameter"}}[kind]
    r = _Reader(path, data, where, keys | {"type"})
    if kind == "stairs_down":
        region = _region(r)
        direction = _axis_direction(r)
        steps = r.integer("steps", 4, lo=1, hi=100)
        rise = r.number("rise", 0.17, lo=0.02, hi=0.5)
        run = r.number("run", 0.28, lo=0.1, hi=2.0)
        along = region[2] - region[0] if direction in (0.0, 180.0) else region[3] - region[1]
        if steps * run > along + 1e-9:
            r.fail(f"{steps} steps of {run} metres do not fit in a region {along:.2f} metres "
                   "long; expected steps x run <= the region's length along direction",
                   "steps")
        return FloorFeature(type=kind, region=region, direction=direction, steps=steps,
                            rise=rise, run=run)
    if kind == "stairs_up":
        return FloorFeature(type=kind, start=r.vector("start", 2),
                            width=r.number("width", 1.0, positive=True),
                            direction=r.number("direction", 0.0),
                            steps=r.integer("steps", 4, lo=1, hi=100),
                            rise=r.number("rise", 0.17, lo=0.02, hi=0.5),
                            run=r.number("run", 0.28, lo=0.1, hi=2.0))
    if kind == "step":
        height = r.number("height")
        if abs(height) < 0.005 or abs(height) > 1.5:
            r.fail(f"{height}: expected a height from 0.005 to 1.5 metres, up (positive) or "
                   "down (negative)", "height")
        return FloorFeature(type=kind, region=_region(r), height=height)
    if kind == "ramp":
        return FloorFeature(type=kind, region=_region(r), direction=_axis_direction(r),
                            drop=r.number("drop", lo=0.005, hi=3.0))
    if kind == "drop_off":
        return FloorFeature(type=kind, region=_region(r), depth=r.number("depth", lo=0.02,
                                                                          hi=100.0))
    a, b = r.vector("from", 2), r.vector("to", 2)
    if math.dist(a, b) < 0.05:
        r.fail("the cable is shorter than 5 centimetres; expected from and to apart", "to")
    return FloorFeature(type=kind, from_=a, to=b,
                        diameter=r.number("diameter", 0.015, lo=0.002, hi=0.2))


def _object(path: str, where: str, data: Any) -> SceneObject:
    r = _Reader(path, data, where, {"class", "position", "size", "yaw", "height",
                                    "elevation"})
    cls = r.text("class", choices=tuple(OBJECT_SIZES))
    size = r.vector("size", 3, OBJECT_SIZES[cls], positive=True)
    if r.has("height"):
        size = (size[0], size[1], r.number("height", positive=True))
    return SceneObject(cls=cls, position=r.vector("position", 2),
                       size=size, yaw=r.number("yaw", 0.0),
                       elevation=r.number("elevation", 0.0, lo=0.0, hi=10.0))


def _extra(path: str, where: str, data: Any) -> ExtraBox:
    r = _Reader(path, data, where, {"type", "center", "size", "yaw", "label"})
    r.text("type", "box", ("box",))
    return ExtraBox(center=r.vector("center", 3),
                    size=r.vector("size", 3, positive=True),
                    yaw=r.number("yaw", 0.0), label=r.text("label", "unknown"))


def parse_scene(data: Any, path: str) -> Scene:
    """Check a parsed scene document and build the :class:`Scene`.

    Raises:
        SceneError: one line naming ``path``, the key path and what was expected.
    """
    top = _Reader(path, data, "", {"name", "description", "scanner", "ground", "room",
                                   "openings", "floor", "objects", "extra"})
    s = _Reader(path, top.data.get("scanner", {}) or {}, "scanner",
                {"position", "height", "yaw", "tilt"})
    scanner = ScannerPose(position=s.vector("position", 2, (0.0, 0.0)),
                          height=s.number("height", 0.75, lo=0.1, hi=5.0),
                          yaw=s.number("yaw", 0.0),
                          tilt=s.vector("tilt", 2, (0.0, 0.0)))
    if any(abs(t) > 20 for t in scanner.tilt):
        s.fail(f"{list(scanner.tilt)}: expected pitch and roll within 20 degrees", "tilt")
    room = _room(path, top.data["room"]) if top.data.get("room") is not None else None
    if room is not None and not _inside(scanner.position, room.outline):
        s.fail(f"{list(scanner.position)} is outside the room's outline; expected the scanner "
               "inside the room", "position")
    if room is not None and scanner.height >= room.height:
        s.fail(f"{scanner.height} is not below the ceiling ({room.height}); expected a lower "
               "scanner", "height")
    openings = tuple(_opening(path, w, d, room) for w, d in top.items("openings"))
    _check_overlaps(path, openings)
    feats = tuple(_feature(path, w, d) for w, d in top.items("floor"))
    objs = tuple(_object(path, w, d) for w, d in top.items("objects"))
    extra = tuple(_extra(path, w, d) for w, d in top.items("extra"))
    return Scene(name=top.text("name", Path(path).stem),
                 description=top.text("description", ""), path=path, scanner=scanner,
                 ground=top.number("ground", 30.0, lo=1.0, hi=200.0), room=room,
                 openings=openings, floor=feats, objects=objs, extra=extra)


def _inside(p: tuple[float, float], poly: tuple[tuple[float, float], ...]) -> bool:
    x, y = p
    inside = False
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1], strict=True):
        if (y0 > y) != (y1 > y) and x < (x1 - x0) * (y - y0) / (y1 - y0) + x0:
            inside = not inside
    return inside


def _check_overlaps(path: str, openings: tuple[Opening, ...]) -> None:
    for i, a in enumerate(openings):
        for j in range(i):
            b = openings[j]
            if a.wall == b.wall and abs(a.at - b.at) < (a.width + b.width) / 2:
                raise SceneError(f"{path}: openings[{i}]: overlaps openings[{j}] in wall "
                                 f"{a.wall}; expected openings apart")


def load_scene(path: str | Path, reader: Callable[[Path], str] | None = None) -> Scene:
    """Read and check a scene file.

    Args:
        path: the YAML file.
        reader: how to read it (tests may pass another); default: UTF-8 text.

    Returns:
        The :class:`Scene`.

    Raises:
        SceneError: the file is missing, not YAML, or not a valid scene (one line).
    """
    p = Path(path)
    if p.suffix.lower() not in (".yaml", ".yml"):
        raise SceneError(f"{p}: not a scene file; expected a scenes/*.yaml file")
    if reader is not None:
        data = parse_yaml(reader(p), str(p), SceneError, expected="a scene mapping")
    else:
        data = read_yaml(p, SceneError, what="scene",
                         expected="a scene mapping (scenes/*.yaml)")
    return parse_scene(data, str(p))
