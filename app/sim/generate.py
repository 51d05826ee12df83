"""Scene generator: rooms nobody tuned for, as people build and furnish them.

:func:`generate_scene` turns one seed into one scene document (``scene-format.md``), and the
same seed always gives the same document. Seeds 0 to 999 are the development set (tune on them
freely); seeds from :data:`VALIDATION_SEED` up are the validation set (measure on it, never tune
on it).

What a scene can hold:

- rooms 3 to 14 metres: rectangles, L-shapes, rooms with columns, corridors, two rooms joined
  by a doorway, and outdoors plazas and pavements along a street (a kerb with ramps);
- furniture as people arrange it: chairs tucked under a table or pulled out, desks with a chair,
  beds with night stands, wardrobes and shelves against walls (shelves side by side), a sofa
  with a side table, clutter on the floor (boxes, bags, shoes), people standing and walking;
- doors anywhere along a wall, also beside furniture and within 0.3 metres of a corner, open
  leaves at any angle, glass doors; windows with any sill;
- floor hazards in varied sizes and orientations: stairs down (seen from the top) and up (seen
  from the bottom), in front of or beside the scanner; drop-offs; raised and sunken platforms,
  sunken ones with a ramp; kerbs with ramps 0.5 to 3 metres wide; cables; low obstacles;
  head-height overhangs (a wall shelf, a sign);
- the scanner 0.5 to 1.8 metres high (or the profile's mount height), up to 15 degrees off
  level, looking into the room.

Everything is placed by rejection sampling on footprints (oriented rectangles), so furniture
never stands in a stairwell or on a cable, and every door's swing is kept clear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from app.analysis.geometry2d import points_in_polygon
from app.sim.scene import OBJECT_SIZES, Scene, parse_scene

VALIDATION_SEED = 1_000_000
DEVELOPMENT_SEEDS = range(0, 1000)
KINDS = ("rectangle", "l_shape", "columns", "corridor", "two_rooms", "plaza", "pavement")
_WEIGHTS = (0.26, 0.16, 0.1, 0.12, 0.12, 0.12, 0.12)


def _r(v: float) -> float:
    return round(float(v), 3) + 0.0


def _rect_poly(cx: float, cy: float, length: float, width: float, yaw_deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [length / 2, width / 2]
    return corners @ np.array([[c, s], [-s, c]]) + [cx, cy]


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons overlap (separating axis test)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for e in edges:
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + 1e-9 or pb.max() <= pa.min() + 1e-9:
                return False
    return True


def _grow(poly: np.ndarray, margin: float) -> np.ndarray:
    c = poly.mean(axis=0)
    d = poly - c
    n = np.linalg.norm(d, axis=1, keepdims=True)
    return c + d * (1 + margin / np.maximum(n, 1e-9))


@dataclass
class _Layout:
    """A scene being built: its document and the footprints taken so far."""

    rng: np.random.Generator
    outline: np.ndarray | None            # None outdoors
    bounds: tuple[float, float, float, float]
    height: float
    taken: list[np.ndarray] = field(default_factory=list)
    doc: dict[str, Any] = field(default_factory=dict)
    words: list[str] = field(default_factory=list)

    def u(self, lo: float, hi: float) -> float:
        """Uniform in [lo, hi]; ``lo`` when the range is empty (the caller's check refuses
        what then does not fit)."""
        return float(self.rng.uniform(lo, hi)) if hi > lo else float(lo)

    def inside(self, poly: np.ndarray, margin: float = 0.0) -> bool:
        if self.outline is None:
            x0, y0, x1, y1 = self.bounds
            return bool((poly[:, 0] >= x0).all() and (poly[:, 0] <= x1).all()
                        and (poly[:, 1] >= y0).all() and (poly[:, 1] <= y1).all())
        test = _grow(poly, margin) if margin else _grow(poly, -0.002)
        return bool(points_in_polygon(test, self.outline).all())

    def free(self, poly: np.ndarray, margin: float = 0.0) -> bool:
        grown = _grow(poly, margin) if margin else poly
        return self.inside(poly) and not any(_overlap(grown, t) for t in self.taken)

    def take(self, poly: np.ndarray) -> None:
        self.taken.append(poly)

    def spot(self, length: float, width: float, yaw: float, margin: float = 0.05,
             tries: int = 40) -> tuple[float, float] | None:
        x0, y0, x1, y1 = self.bounds
        for _ in range(tries):
            cx, cy = self.u(x0, x1), self.u(y0, y1)
            poly = _rect_poly(cx, cy, length, width, yaw)
            if self.free(poly, margin):
                return cx, cy
        return None

    def add_object(self, cls: str, pos: tuple[float, float], yaw: float,
                   size: tuple[float, float, float] | None = None,
                   elevation: float = 0.0) -> None:
        item: dict[str, Any] = {"class": cls, "position": [_r(pos[0]), _r(pos[1])],
                                "yaw": _r(yaw % 360.0)}
        if size is not None:
            item["size"] = [_r(v) for v in size]
        if elevation:
            item["elevation"] = _r(elevation)
        self.doc.setdefault("objects", []).append(item)

    def walls(self) -> list[tuple[int, np.ndarray, np.ndarray, float]]:
        """Each wall of the outline: index, start, unit direction (inward normal is its left
        turn), length."""
        if self.outline is None:
            return []
        out = []
        n = len(self.outline)
        for i in range(n):
            a, b = self.outline[i], self.outline[(i + 1) % n]
            length = float(np.linalg.norm(b - a))
            out.append((i, a, (b - a) / length, length))
        return out


# ---------------------------------------------------------------------------------------------
# Rooms

def _room_outline(lay: _Layout, kind: str) -> list[list[float]]:
    u = lay.u
    if kind == "corridor":
        w, d = u(6.0, 14.0), u(1.5, 2.6)
        return [[0, 0], [w, 0], [w, d], [0, d]]
    if kind == "l_shape":
        w, d = u(5.0, 14.0), u(4.0, 12.0)
        cw, cd = u(0.3, 0.6) * w, u(0.3, 0.6) * d
        return [[0, 0], [w, 0], [w, d - cd], [w - cw, d - cd], [w - cw, d], [0, d]]
    if kind == "two_rooms":
        w, d = u(7.0, 14.0), u(3.0, 7.0)
        return [[0, 0], [w, 0], [w, d], [0, d]]
    w = 3.0 + 11.0 * float(lay.rng.random()) ** 1.5         # small rooms as often as halls
    d = u(3.0, min(10.0, w + 1.0))
    return [[0, 0], [w, 0], [w, d], [0, d]]


def _partition(lay: _Layout, t: float) -> None:
    """The wall between two rooms, with a doorway (free geometry labelled wall)."""
    x0, y0, x1, y1 = lay.bounds
    px = x0 + lay.u(0.35, 0.65) * (x1 - x0)
    door_w = lay.u(0.8, 1.4)
    at = lay.u(y0 + 0.1 + door_w / 2, y1 - 0.1 - door_w / 2)
    lo, hi = at - door_w / 2, at + door_w / 2
    top = min(2.1, lay.height - 0.2)
    extra = lay.doc.setdefault("extra", [])
    for a, b in ((y0, lo), (hi, y1)):
        if b - a > 0.02:
            extra.append({"type": "box", "center": [_r(px), _r((a + b) / 2), _r(lay.height / 2)],
                          "size": [t, _r(b - a), _r(lay.height)], "label": "wall"})
    extra.append({"type": "box", "center": [_r(px), _r(at), _r((top + lay.height) / 2)],
                  "size": [t, _r(door_w), _r(lay.height - top)], "label": "wall"})
    for a, b in ((y0, lo), (hi, y1)):
        lay.take(np.array([[px - t / 2, a], [px + t / 2, a], [px + t / 2, b], [px - t / 2, b]]))
    lay.take(_rect_poly(px, at, 1.4, door_w, 0.0))            # the doorway kept passable
    lay.words.append(f"a doorway {door_w:.1f} metres wide into a second room")


def _openings(lay: _Layout) -> None:
    """Doors anywhere (near corners too; open at any angle; some glass) and windows."""
    walls = lay.walls()
    used: dict[int, list[tuple[float, float]]] = {}
    ops = lay.doc.setdefault("openings", [])
    n_doors = int(lay.rng.choice([0, 1, 1, 2, 2, 3]))
    n_windows = int(lay.rng.choice([0, 1, 1, 2, 3]))
    for kind, count in (("door", n_doors), ("window", n_windows)):
        for _ in range(count):
            i, a, u, length = walls[int(lay.rng.integers(len(walls)))]
            width = lay.u(0.75, 1.1) if kind == "door" else lay.u(0.6, min(2.5, length - 0.2))
            if length < width + 0.2:
                continue
            near_corner = kind == "door" and lay.rng.random() < 0.3
            gap = lay.u(0.03, 0.3) if near_corner else lay.u(0.1, length - width - 0.1)
            at = gap + width / 2 if lay.rng.random() < 0.5 else length - gap - width / 2
            at = min(max(at, width / 2 + 0.02), length - width / 2 - 0.02)
            if any(abs(at - c) < (width + w2) / 2 + 0.1 for c, w2 in used.get(i, [])):
                continue
            used.setdefault(i, []).append((at, width))
            inward = np.array([-u[1], u[0]])
            centre = a + u * at
            if kind == "door":
                door_h = min(lay.u(1.95, 2.15), lay.height - 0.1)
                item: dict[str, Any] = {"type": "door", "wall": i, "at": _r(at),
                                        "width": _r(width), "height": _r(door_h)}
                state = "open" if lay.rng.random() < 0.5 else "closed"
                item["state"] = state
                swing_in = lay.rng.random() < 0.6
                if state == "open":
                    item["swing"] = "into" if swing_in else "out"
                    if lay.rng.random() < 0.7:
                        item["angle"] = _r(lay.u(15.0, 165.0))
                if lay.rng.random() < 0.15:
                    item["glass"] = True
                ops.append(item)
                # keep the swing (or the way through) clear of furniture
                depth = width if state == "open" and swing_in else 0.7
                c = centre + inward * depth / 2
                lay.take(_rect_poly(c[0], c[1], width + 0.1, depth,
                                    math.degrees(math.atan2(u[1], u[0]))))
            else:
                sill = lay.u(0.0, 1.5) if lay.rng.random() < 0.3 else lay.u(0.6, 1.1)
                top = min(lay.height - 0.1, sill + lay.u(0.6, 1.6))
                if top - sill < 0.3:
                    continue
                ops.append({"type": "window", "wall": i, "at": _r(at), "width": _r(width),
                            "sill": _r(sill), "top": _r(top)})
    doors = sum(1 for o in ops if o["type"] == "door")
    windows = len(ops) - doors
    if doors:
        lay.words.append(f"{doors} door{'s' * (doors > 1)}")
    if windows:
        lay.words.append(f"{windows} window{'s' * (windows > 1)}")


# ---------------------------------------------------------------------------------------------
# Furniture

def _against_wall(lay: _Layout, length: float, depth: float, gap: float = 0.02,
                  tries: int = 30) -> tuple[float, float, float] | None:
    """A place with its back to a wall: centre x, y and the yaw of the length along the wall
    (its local -y towards the wall)."""
    walls = lay.walls()
    if not walls:
        return None
    for _ in range(tries):
        i, a, u, wl = walls[int(lay.rng.integers(len(walls)))]
        if wl < length + 0.1:
            continue
        s = lay.u(length / 2 + 0.02, wl - length / 2 - 0.02)
        inward = np.array([-u[1], u[0]])
        c = a + u * s + inward * (depth / 2 + gap)
        yaw = math.degrees(math.atan2(u[1], u[0]))
        poly = _rect_poly(c[0], c[1], length, depth, yaw)
        if lay.free(poly, 0.02):
            lay.take(poly)
            return float(c[0]), float(c[1]), yaw
    return None


def _table_group(lay: _Layout) -> bool:
    tl, tw = lay.u(0.8, 2.0), lay.u(0.6, 1.0)
    yaw = float(lay.rng.choice([0.0, 90.0])) if lay.rng.random() < 0.7 else lay.u(0, 180)
    spot = lay.spot(tl + 1.2, tw + 1.2, yaw, 0.05)
    if spot is None:
        return False
    cx, cy = spot
    lay.take(_rect_poly(cx, cy, tl + 1.2, tw + 1.2, yaw))
    cls = "table"
    lay.add_object(cls, (cx, cy), yaw, (tl, tw, lay.u(0.7, 0.76)))
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    ex, ey = np.array([c, s]), np.array([-s, c])
    seats = []
    for side in (-1, 1):                          # along the long sides
        k = max(1, int(tl // 0.6))
        for j in range(k):
            seats.append((ey * side, ex * ((j + 0.5) / k - 0.5) * tl, tw / 2))
    for side in (-1, 1):                          # at the ends
        seats.append((ex * side, np.zeros(2), tl / 2))
    chosen = lay.rng.permutation(len(seats))[:int(lay.rng.integers(1, min(6, len(seats)) + 1))]
    tucked = 0
    for k in chosen:
        normal, along, half = seats[k]
        tuck = lay.rng.random() < 0.45
        out = half + (lay.u(-0.12, 0.05) if tuck else lay.u(0.3, 0.55))
        pos = np.array([cx, cy]) + along + normal * out
        face = math.degrees(math.atan2(-normal[1], -normal[0])) + lay.u(-20, 20) * (not tuck)
        lay.add_object("chair", (pos[0], pos[1]), face)
        tucked += tuck
    lay.words.append(f"a table with {len(chosen)} chair{'s' * (len(chosen) > 1)}"
                     + (f", {tucked} tucked under it" if tucked else ""))
    return True


def _desk(lay: _Layout) -> bool:
    dl, dd = lay.u(1.0, 1.6), lay.u(0.55, 0.8)
    at = _against_wall(lay, dl, dd + 0.7)
    if at is None:
        return False
    cx, cy, yaw = at
    inward = np.array([-math.sin(math.radians(yaw)), math.cos(math.radians(yaw))])
    c = np.array([cx, cy]) - inward * 0.35
    lay.add_object("desk", (c[0], c[1]), yaw + 180.0, (dl, dd, 0.74))
    chair = c + inward * (dd / 2 + lay.u(0.0, 0.45))
    lay.add_object("chair", (chair[0], chair[1]), yaw - 90.0 + lay.u(-25, 25))
    lay.words.append("a desk with a chair")
    return True


def _bed(lay: _Layout) -> bool:
    length, width = lay.u(1.9, 2.1), float(lay.rng.choice([0.9, 1.4, 1.6, 1.8]))
    walls = lay.walls()
    for _ in range(20):
        i, a, u, wl = walls[int(lay.rng.integers(len(walls)))]
        if wl < width + 1.2:
            continue
        s = lay.u(width / 2 + 0.5, wl - width / 2 - 0.5)
        inward = np.array([-u[1], u[0]])
        c = a + u * s + inward * (length / 2 + 0.02)
        yaw = math.degrees(math.atan2(inward[1], inward[0]))      # headboard to the wall
        poly = _rect_poly(c[0], c[1], length, width + 1.0, yaw)
        if not lay.free(poly, 0.02):
            continue
        lay.take(poly)
        lay.add_object("bed", (c[0], c[1]), yaw, (length, width, lay.u(0.45, 0.6)))
        stands = int(lay.rng.integers(1, 3))
        for side in (-1, 1)[:stands]:
            p = a + u * (s + side * (width / 2 + 0.27)) + inward * 0.24
            lay.add_object("nightstand", (p[0], p[1]), yaw - 90.0,
                           (0.45, 0.4, lay.u(0.45, 0.6)))
        lay.words.append(f"a bed with {stands} night stand{'s' * (stands > 1)}")
        return True
    return False


def _along_wall(lay: _Layout) -> bool:
    """A wardrobe, a cupboard, shelves side by side or a sofa with a side table."""
    choice = lay.rng.random()
    if choice < 0.3:
        return _one_against_wall(lay, "wardrobe", (
            lay.u(0.8, 2.0), lay.u(0.55, 0.65), lay.u(1.8, min(2.3, lay.height - 0.1))))
    if choice < 0.6:
        n = int(lay.rng.integers(1, 4))
        each = lay.u(0.6, 1.0)
        depth, h = lay.u(0.28, 0.4), lay.u(1.0, min(2.2, lay.height - 0.1))
        at = _against_wall(lay, each * n, depth)
        if at is None:
            return False
        cx, cy, yaw = at
        u = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
        for k in range(n):
            p = np.array([cx, cy]) + u * (k - (n - 1) / 2) * each
            lay.add_object("shelf", (p[0], p[1]), yaw, (each, depth, h))
        lay.words.append("shelves side by side" if n > 1 else "a shelf")
        return True
    if choice < 0.8:
        length = lay.u(1.6, 2.4)
        at = _against_wall(lay, length + 0.6, 0.9)
        if at is None:
            return False
        cx, cy, yaw = at
        u = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
        lay.add_object("sofa", (cx - u[0] * 0.3, cy - u[1] * 0.3), yaw, (length, 0.9, 0.85))
        p = np.array([cx, cy]) + u * (length / 2)
        lay.add_object("table", (p[0], p[1]), yaw, (0.45, 0.45, lay.u(0.45, 0.6)))
        lay.words.append("a sofa with a side table")
        return True
    return _one_against_wall(lay, "cupboard", (lay.u(0.6, 1.4), lay.u(0.4, 0.6),
                                               lay.u(0.8, 2.0)))


def _one_against_wall(lay: _Layout, cls: str, size: tuple[float, float, float]) -> bool:
    at = _against_wall(lay, size[0], size[1])
    if at is None:
        return False
    lay.add_object(cls, at[:2], at[2], size)
    lay.words.append(f"a {cls}")
    return True


def _loose(lay: _Layout, outdoor: bool) -> None:
    """Clutter, people, lamps and bins, each where it fits."""
    counts = {"box": int(lay.rng.integers(0, 3)), "bag": int(lay.rng.integers(0, 2)),
              "shoes": int(lay.rng.integers(0, 2)), "person": int(lay.rng.integers(0, 3)),
              "bin": int(lay.rng.integers(0, 2)),
              "lamp": 0 if outdoor else int(lay.rng.integers(0, 2))}
    if outdoor:
        counts.update(pole=int(lay.rng.integers(1, 4)), bench=int(lay.rng.integers(0, 3)),
                      shoes=0)
    said = []
    for cls, n in counts.items():
        for _ in range(n):
            base = OBJECT_SIZES[cls]
            if cls == "box":
                size = (lay.u(0.2, 0.6), lay.u(0.2, 0.5), lay.u(0.1, 0.6))
            elif cls == "person":
                size = (lay.u(0.4, 0.5), lay.u(0.25, 0.32), lay.u(1.5, 1.95))
            else:
                size = base
            yaw = lay.u(0, 360)
            spot = lay.spot(size[0], size[1], yaw, 0.1)
            if spot is None:
                continue
            lay.take(_rect_poly(*spot, size[0], size[1], yaw))
            lay.add_object(cls, spot, yaw, size)
            said.append(cls)
    for cls in dict.fromkeys(said):
        k = said.count(cls)
        word = {"box": "boxes", "shoes": "pairs of shoes", "bench": "benches",
                "person": "people"}.get(cls, cls + "s") if k > 1 else {
            "shoes": "pair of shoes"}.get(cls, cls)
        lay.words.append(f"{k} {word}" if k > 1 else f"a {word}")


def _overhang(lay: _Layout, outdoor: bool) -> None:
    """A head-height overhang: a wall shelf or a sign sticking out of a wall, or on a pole."""
    if outdoor:
        spot = lay.spot(0.9, 0.3, 0.0, 0.3)
        if spot is None:
            return
        yaw = lay.u(0, 360)
        lay.take(_rect_poly(*spot, 0.3, 0.3, 0.0))
        lay.add_object("pole", spot, 0.0, (0.08, 0.08, 2.6))
        c = np.array(spot) + 0.45 * np.array([math.cos(math.radians(yaw)),
                                               math.sin(math.radians(yaw))])
        lay.add_object("sign", (c[0], c[1]), yaw, (0.8, 0.04, 0.4), lay.u(1.5, 1.95))
        lay.words.append("a sign at head height on a pole")
        return
    if lay.rng.random() < 0.5:
        size = (lay.u(0.6, 1.4), lay.u(0.22, 0.35), lay.u(0.25, 0.4))
        at = _against_wall(lay, size[0], size[1], gap=0.0)
        if at is None:
            return
        lay.add_object("shelf", at[:2], at[2], size, lay.u(1.2, 1.7))
        lay.words.append("a shelf on the wall at head height")
        return
    walls = lay.walls()
    i, a, u, wl = walls[int(lay.rng.integers(len(walls)))]
    if wl < 1.0:
        return
    inward = np.array([-u[1], u[0]])
    c = a + u * lay.u(0.5, wl - 0.5) + inward * 0.4
    yaw = math.degrees(math.atan2(inward[1], inward[0]))
    poly = _rect_poly(c[0], c[1], 0.8, 0.05, yaw)
    if lay.free(poly):
        lay.add_object("sign", (c[0], c[1]), yaw, (0.8, 0.04, 0.35),
                       min(lay.u(1.6, 2.0), lay.height - 0.5))
        lay.words.append("a sign sticking out of a wall at head height")


# ---------------------------------------------------------------------------------------------
# The floor

def _region_feature(lay: _Layout, along: float, across: float, direction: float,
                    scanner: np.ndarray, near_wall: bool) -> list[float] | None:
    """An axis-aligned region ``along`` x ``across`` (along ``direction``), free and inside,
    between 1 and 6 metres from the scanner; against a wall when ``near_wall``."""
    sx, sy = (along, across) if direction in (0.0, 180.0) else (across, along)
    x0, y0, x1, y1 = lay.bounds
    for _ in range(60):
        if near_wall and lay.outline is not None:
            cx = float(lay.rng.choice([x0 + sx / 2, x1 - sx / 2, lay.u(x0 + sx / 2, x1 - sx / 2)]))
            cy = float(lay.rng.choice([y0 + sy / 2, y1 - sy / 2, lay.u(y0 + sy / 2, y1 - sy / 2)]))
        else:
            d, b = lay.u(1.2, 5.5), lay.u(0, 2 * math.pi)
            cx, cy = scanner[0] + d * math.cos(b), scanner[1] + d * math.sin(b)
        poly = _rect_poly(cx, cy, sx, sy, 0.0)
        dist = float(np.min(np.hypot(*(poly - scanner).T)))
        if points_in_polygon(scanner[None], poly)[0] or dist < 0.8 \
                or np.hypot(cx - scanner[0], cy - scanner[1]) > 6.5:
            continue
        if lay.free(poly, 0.05):
            lay.take(_grow(poly, 0.3))
            return [_r(cx - sx / 2), _r(cy - sy / 2), _r(cx + sx / 2), _r(cy + sy / 2)]
    return None


def _hazards(lay: _Layout, scanner: np.ndarray, outdoor: bool) -> None:
    floor = lay.doc.setdefault("floor", [])
    kinds = ["stairs_down", "stairs_up", "step_up", "step_down", "drop_off", "cable"]
    n = int(lay.rng.choice([0, 1, 1, 2, 2, 3]))
    for kind in lay.rng.choice(kinds, size=n, replace=True):
        direction = float(lay.rng.choice([0.0, 90.0, 180.0, 270.0]))
        if kind == "stairs_down":
            steps, run = int(lay.rng.integers(2, 13)), lay.u(0.25, 0.33)
            rise, width = lay.u(0.14, 0.2), lay.u(0.9, 2.0)
            region = _region_feature(lay, steps * run + lay.u(0, 1.0), width, direction,
                                     scanner, lay.rng.random() < 0.6)
            if region:
                floor.append({"type": "stairs_down", "region": region, "direction": direction,
                              "steps": steps, "rise": _r(rise), "run": _r(run)})
                lay.words.append(f"stairs down, {steps} steps")
        elif kind == "stairs_up":
            rise = lay.u(0.14, 0.2)
            top = lay.height - 0.4 if lay.outline is not None else 3.0
            steps = int(min(int(lay.rng.integers(2, 13)), top // rise))
            run, width = lay.u(0.25, 0.33), lay.u(0.9, 2.5)
            direction = direction if lay.rng.random() < 0.7 else lay.u(0, 360)
            u = np.array([math.cos(math.radians(direction)), math.sin(math.radians(direction))])
            for _ in range(40):
                d, b = lay.u(1.0, 5.0), lay.u(0, 2 * math.pi)
                start = scanner + d * np.array([math.cos(b), math.sin(b)])
                mid = start + u * steps * run / 2
                poly = _rect_poly(mid[0], mid[1], steps * run, width, direction)
                if np.min(np.hypot(*(poly - scanner).T)) > 0.8 and lay.free(poly, 0.1):
                    lay.take(_grow(poly, 0.3))
                    floor.append({"type": "stairs_up", "start": [_r(start[0]), _r(start[1])],
                                  "width": _r(width), "direction": _r(direction),
                                  "steps": steps, "rise": _r(rise), "run": _r(run)})
                    lay.words.append(f"stairs up, {steps} steps")
                    break
        elif kind in ("step_up", "step_down"):
            h = lay.u(0.05, 0.45) * (1 if kind == "step_up" else -1)
            region = _region_feature(lay, lay.u(0.8, 3.5), lay.u(0.8, 3.5), 0.0, scanner,
                                     lay.rng.random() < 0.5)
            if region:
                floor.append({"type": "step", "region": region, "height": _r(h)})
                word = "a raised platform" if h > 0 else "a sunken floor"
                if h < 0 and lay.rng.random() < 0.5:
                    _ramp_into(lay, floor, region, -h)
                    word += " with a ramp"
                lay.words.append(f"{word}, {abs(h) * 100:.0f} centimetres")
        elif kind == "drop_off":
            depth = lay.u(0.2, 1.5)
            region = _region_feature(lay, lay.u(1.0, 4.0), lay.u(1.0, 4.0), 0.0, scanner, True)
            if region:
                floor.append({"type": "drop_off", "region": region, "depth": _r(depth)})
                lay.words.append(f"a drop-off of {depth * 100:.0f} centimetres")
        else:
            length, yaw = lay.u(0.5, 3.0), lay.u(0, 180)
            spot = lay.spot(length, 0.1, yaw, 0.02)
            if spot:
                c = np.array(spot)
                along = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
                p0, p1 = c - along * length / 2, c + along * length / 2
                lay.take(_rect_poly(*spot, length, 0.12, yaw))
                floor.append({"type": "cable", "from": [_r(p0[0]), _r(p0[1])],
                              "to": [_r(p1[0]), _r(p1[1])], "diameter": _r(lay.u(0.006, 0.03))})
                lay.words.append("a cable on the floor")


def _ramp_into(lay: _Layout, floor: list[dict], region: list[float], drop: float) -> None:
    """A ramp 0.5 to 3 metres wide inside a lower region, from one of its edges down."""
    x0, y0, x1, y1 = region
    direction = float(lay.rng.choice([0.0, 90.0, 180.0, 270.0]))
    along_len = (x1 - x0) if direction in (0.0, 180.0) else (y1 - y0)
    across_len = (y1 - y0) if direction in (0.0, 180.0) else (x1 - x0)
    length = min(along_len * 0.9, max(0.6, drop * lay.u(6.0, 12.0)))
    width = min(across_len, lay.u(0.5, 3.0))
    off = lay.u(0, across_len - width)
    if direction == 0.0:
        r = [x0, y0 + off, x0 + length, y0 + off + width]
    elif direction == 180.0:
        r = [x1 - length, y0 + off, x1, y0 + off + width]
    elif direction == 90.0:
        r = [x0 + off, y0, x0 + off + width, y0 + length]
    else:
        r = [x0 + off, y1 - length, x0 + off + width, y1]
    floor.append({"type": "ramp", "region": [_r(v) for v in r], "direction": direction,
                  "drop": _r(drop)})


def _kerb(lay: _Layout, scanner: np.ndarray) -> None:
    """A pavement's kerb along a long straight edge, down to the road, with ramps."""
    direction = float(lay.rng.choice([0.0, 90.0, 180.0, 270.0]))
    dist, depth = lay.u(1.5, 5.0), lay.u(0.06, 0.2)
    sx, sy = scanner
    far = 28.0
    region = {0.0: [sx + dist, sy - far, sx + far, sy + far],
              180.0: [sx - far, sy - far, sx - dist, sy + far],
              90.0: [sx - far, sy + dist, sx + far, sy + far],
              270.0: [sx - far, sy - far, sx + far, sy - dist]}[direction]
    floor = lay.doc.setdefault("floor", [])
    floor.append({"type": "drop_off", "region": [_r(v) for v in region], "depth": _r(depth)})
    lay.take(np.array([[region[0], region[1]], [region[2], region[1]], [region[2], region[3]],
                       [region[0], region[3]]]))
    ramps = int(lay.rng.integers(0, 3))
    for _ in range(ramps):
        width, length = lay.u(0.5, 3.0), max(0.6, depth * lay.u(8.0, 14.0))
        off = lay.u(-5.0, 5.0)
        if direction in (0.0, 180.0):
            x = region[0] if direction == 0.0 else region[2] - length
            r = [x, sy + off - width / 2, x + length, sy + off + width / 2]
        else:
            y = region[1] if direction == 90.0 else region[3] - length
            r = [sx + off - width / 2, y, sx + off + width / 2, y + length]
        if any(f["type"] == "ramp" and not (r[2] < f["region"][0] or f["region"][2] < r[0]
                                            or r[3] < f["region"][1] or f["region"][3] < r[1])
               for f in floor):
            continue
        floor.append({"type": "ramp", "region": [_r(v) for v in r], "direction": direction,
                      "drop": _r(depth)})
    lay.words.append(f"a kerb of {depth * 100:.0f} centimetres down to the road, "
                     f"{dist:.1f} metres away" + (f", with {ramps} ramp{'s' * (ramps > 1)}"
                                                  if ramps else ""))


# ---------------------------------------------------------------------------------------------
# The whole scene

def _scanner(lay: _Layout, mount_height: float | None) -> np.ndarray:
    x0, y0, x1, y1 = lay.bounds
    for _ in range(200):
        p = np.array([lay.u(x0 + 0.6, x1 - 0.6), lay.u(y0 + 0.6, y1 - 0.6)])
        if lay.free(_rect_poly(p[0], p[1], 1.0, 1.0, 0.0)):
            break
    lay.take(_rect_poly(p[0], p[1], 1.0, 1.0, 0.0))       # room to stand
    ceiling = lay.height - 0.3 if lay.outline is not None else 3.0
    drawn = lay.u(0.5, 1.8)              # drawn either way: a profile changes nothing else
    height = mount_height if mount_height is not None else drawn
    height = min(height, ceiling)
    if lay.rng.random() < 0.4:
        tilt = [lay.u(-1.0, 1.0), lay.u(-1.0, 1.0)]
    else:
        mag, ang = lay.u(1.0, 15.0), lay.u(0, 2 * math.pi)
        tilt = [mag * math.cos(ang), mag * math.sin(ang)]
    lay.doc["scanner"] = {"position": [_r(p[0]), _r(p[1])], "height": _r(height),
                          "yaw": 0.0, "tilt": [_r(tilt[0]), _r(tilt[1])]}
    return p


def _look(lay: _Layout, scanner: np.ndarray) -> None:
    """Turn the scanner towards something in the room: a hazard, the room's middle or any way."""
    doc = lay.doc
    targets = []
    for f in doc.get("floor", []):
        if "region" in f and f["type"] != "drop_off":
            r = f["region"]
            targets.append(((r[0] + r[2]) / 2, (r[1] + r[3]) / 2))
        elif "start" in f:
            targets.append(tuple(f["start"]))
    x0, y0, x1, y1 = lay.bounds
    targets.append(((x0 + x1) / 2, (y0 + y1) / 2))
    t = targets[int(lay.rng.integers(len(targets)))]
    if lay.rng.random() < 0.2 or np.hypot(t[0] - scanner[0], t[1] - scanner[1]) < 0.5:
        yaw = lay.u(0, 360)
    else:
        yaw = math.degrees(math.atan2(t[1] - scanner[1], t[0] - scanner[0])) + lay.u(-30, 30)
    doc["scanner"]["yaw"] = _r(yaw % 360.0)


def generate_scene(seed: int, mount_height: float | None = None) -> dict[str, Any]:
    """One scene document (``scene-format.md``) from ``seed``; the same seed, the same scene.

    Args:
        seed: any whole number >= 0 (0-999 development, from 1,000,000 validation).
        mount_height: the scanner's height when the sensor profile fixes it (metres), else
            None for 0.5 to 1.8 metres.
    """
    rng = np.random.default_rng([seed, 14])
    kind = str(rng.choice(KINDS, p=_WEIGHTS))
    outdoor = kind in ("plaza", "pavement")
    if outdoor:
        r = 12.0
        lay = _Layout(rng, None, (-r, -r, r, r), 3.0)
        lay.doc = {"name": f"generated {seed}", "description": "", "ground": 30}
        scanner = _scanner(lay, mount_height)
        if kind == "pavement":
            _kerb(lay, scanner)
        _hazards(lay, scanner, True)
        _overhang(lay, True)
        _loose(lay, True)
        where = "Outdoors on a pavement" if kind == "pavement" else "Outdoors on a plaza"
    else:
        height = float(rng.uniform(2.4, 3.5))
        lay = _Layout(rng, None, (0, 0, 0, 0), height)
        outline = _room_outline(lay, kind)
        lay.outline = np.array(outline, dtype=np.float64)
        xs, ys = lay.outline[:, 0], lay.outline[:, 1]
        lay.bounds = (float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max()))
        t = 0.12
        lay.doc = {"name": f"generated {seed}", "description": "",
                   "room": {"outline": [[_r(x), _r(y)] for x, y in outline],
                            "height": _r(height), "ceiling": True, "wall_thickness": t}}
        _openings(lay)
        if kind == "two_rooms":
            _partition(lay, t)
        if kind == "columns":
            n = int(rng.integers(1, 5))
            for _ in range(n):
                side = lay.u(0.25, 0.5)
                spot = lay.spot(side, side, 0.0, 0.4)
                if spot:
                    lay.take(_rect_poly(*spot, side, side, 0.0))
                    lay.add_object("pole", spot, 0.0, (side, side, _r(height)))
            lay.words.append("columns")
        scanner = _scanner(lay, mount_height)
        _hazards(lay, scanner, False)
        placers = [_table_group, _desk, _bed, _along_wall, _along_wall]
        area = float(np.ptp(xs) * np.ptp(ys))
        for _ in range(int(rng.integers(0, 2 + int(area // 12)))):
            placers[int(rng.integers(len(placers)))](lay)
        if rng.random() < 0.35:
            _overhang(lay, False)
        _loose(lay, False)
        w, d = lay.bounds[2] - lay.bounds[0], lay.bounds[3] - lay.bounds[1]
        where = {"l_shape": "An L-shaped room", "corridor": "A corridor",
                 "two_rooms": "Two rooms", "columns": "A hall with columns"}.get(kind, "A room")
        where += f" {w:.1f} by {d:.1f} metres"
    _look(lay, scanner)
    lay.doc["description"] = (where + (", with " + ", ".join(lay.words) if lay.words else "")
                              + ". Generated from seed " + str(seed) + ".")
    for key in ("openings", "floor", "objects", "extra"):
        if not lay.doc.get(key):
            lay.doc.pop(key, None)
    return lay.doc


def scene_file_name(seed: int) -> str:
    """The file name of the generated scene of ``seed``."""
    return f"generated-{seed:07d}.yaml"


def generated_scene(seed: int, mount_height: float | None = None) -> Scene:
    """The generated scene of ``seed``, loaded as a scene file would be."""
    return parse_scene(generate_scene(seed, mount_height), f"generated/{scene_file_name(seed)}")


def scene_text(doc: dict[str, Any]) -> str:
    """A scene document as YAML text (lists of numbers on one line)."""
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def write_scenes(out: Path, seed: int, count: int,
                 mount_height: float | None = None) -> list[Path]:
    """Write ``count`` scene files for seeds ``seed`` .. ``seed + count - 1`` into ``out``.

    Each document is checked by the scene loader before it is written.
    """
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for s in range(seed, seed + count):
        doc = generate_scene(s, mount_height)
        name = scene_file_name(s)
        parse_scene(doc, str(out / name))
        path = out / name
        tmp = path.with_name(f".{name}.part")
        tmp.write_text(scene_text(doc), encoding="utf-8")
        tmp.replace(path)
        paths.append(path)
    return paths
