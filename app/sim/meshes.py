"""Labelled triangle meshes for every element of a scene.

Each element (a wall piece, a door leaf, a chair, a stair tread ...) becomes one mesh with a
label (``floor``, ``ceiling``, ``wall``, ``door``, ``window``, ``stairs``, ``step``, ``ramp``,
``drop_off``, ``cable`` or an object class) and an instance name, so a ray's geometry id tells
what it hit. The floor is an exact rectilinear decomposition of the ground around its features
(stairwells, platforms, ramps, kerbs), with vertical faces wherever two pieces meet at
different heights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from app.sim.scene import FloorFeature, Scene, SceneObject

_BOX_TRIS = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                      [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]],
                     dtype=np.int64)


@dataclass(frozen=True)
class Part:
    """One labelled mesh: ``vertices (V, 3)``, ``triangles (T, 3)``, its label and instance."""

    vertices: np.ndarray
    triangles: np.ndarray
    label: str
    instance: str
    glass: bool = False     # most beams pass it (a glass door's leaf, a window's pane)


def _rot_z(yaw_deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def box(center: tuple[float, float, float] | np.ndarray,
        size: tuple[float, float, float] | np.ndarray,
        yaw_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """A box's vertices and triangles, turned ``yaw_deg`` about z around its centre."""
    half = np.asarray(size, dtype=np.float64) / 2.0
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                       dtype=np.float64) * half
    return corners @ _rot_z(yaw_deg).T + np.asarray(center, dtype=np.float64), _BOX_TRIS


def quad(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray,
         p3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two triangles over the corners ``p0 p1 p2 p3`` in order around the quad."""
    return np.array([p0, p1, p2, p3], dtype=np.float64), np.array([[0, 1, 2], [0, 2, 3]])


def _cylinder(radius: float, height: float, resolution: int = 16) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    m = o3d.geometry.TriangleMesh.create_cylinder(radius, height, resolution=resolution,
                                                  split=1)
    v = np.asarray(m.vertices) + [0.0, 0.0, height / 2.0]
    return v, np.asarray(m.triangles, dtype=np.int64)


def _sphere(radius: float) -> tuple[np.ndarray, np.ndarray]:
    m = o3d.geometry.TriangleMesh.create_sphere(radius, resolution=10)
    return np.asarray(m.vertices), np.asarray(m.triangles, dtype=np.int64)


def _merge(pieces: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    verts, tris, base = [], [], 0
    for v, t in pieces:
        verts.append(v)
        tris.append(t + base)
        base += len(v)
    return np.concatenate(verts), np.concatenate(tris)


# ---------------------------------------------------------------------------------------------
# Objects: realistic shapes built from boxes and cylinders, in the object's own frame
# (x along its length, y along its width, z up, origin on the floor at its centre).

def _object_pieces(obj: SceneObject) -> list[tuple[np.ndarray, np.ndarray]]:
    length, width, height = obj.size
    hl, hw = length / 2.0, width / 2.0
    out: list[tuple[np.ndarray, np.ndarray]] = []

    def add_box(cx: float, cy: float, z0: float, sx: float, sy: float, z1: float) -> None:
        out.append(box((cx, cy, (z0 + z1) / 2.0), (sx, sy, z1 - z0)))

    cls = obj.cls
    if cls in ("chair", "table", "desk", "bench"):
        top = {"chair": min(0.46, height * 0.52), "bench": height}.get(cls, height)
        slab = 0.04
        add_box(0, 0, top - slab, length, width, top)
        leg = 0.035 if cls == "chair" else 0.05
        if cls in ("desk", "bench"):
            # two side panels (and a modesty panel on a desk)
            for sx in (-1, 1):
                add_box(sx * (hl - 0.025), 0, 0, 0.03, width * 0.9, top - slab)
            if cls == "desk":
                add_box(0, hw - 0.03, 0.3, length - 0.06, 0.02, top - slab)
        else:
            for sx in (-1, 1):
                for sy in (-1, 1):
                    add_box(sx * (hl - leg), sy * (hw - leg), 0, leg, leg, top - slab)
        if cls == "chair":
            add_box(-hl + 0.02, 0, top, 0.04, width, height)
    elif cls == "sofa":
        seat = min(0.42, height * 0.5)
        arm = min(0.62, height * 0.75)
        add_box(0, 0, 0.05, length, width, seat)
        add_box(0, -hw + 0.1, seat, length, 0.2, height)          # back along the -y side
        for sx in (-1, 1):
            add_box(sx * (hl - 0.1), 0.1, seat, 0.2, width - 0.2, arm)
        for sx in (-1, 1):                                           # short feet
            for sy in (-1, 1):
                add_box(sx * (hl - 0.08), sy * (hw - 0.08), 0, 0.05, 0.05, 0.05)
    elif cls in ("cupboard", "box", "bag"):
        add_box(0, 0, 0, length, width, height)
    elif cls in ("wardrobe", "nightstand"):
        add_box(0, 0.01, 0, length - 0.04, width - 0.04, 0.06)      # a recessed plinth
        add_box(0, 0, 0.06, length, width, height)
    elif cls == "bed":
        frame = min(0.3, height * 0.55)
        for sx in (-1, 1):                                           # four short legs
            for sy in (-1, 1):
                add_box(sx * (hl - 0.04), sy * (hw - 0.04), 0, 0.06, 0.06, 0.12)
        add_box(0, 0, 0.12, length, width, frame)
        add_box(0.02, 0, frame, length - 0.06, width - 0.06, height)  # the mattress
        add_box(-hl + 0.03, 0, 0, 0.06, width, max(height + 0.35, 0.9))  # the headboard
    elif cls == "shoes":
        for sy in (-1, 1):
            add_box(0, sy * width / 4, 0, length, width * 0.4, height)
    elif cls == "sign":
        add_box(0, 0, 0, length, width, height)
    elif cls == "shelf":
        for sx in (-1, 1):
            add_box(sx * (hl - 0.01), 0, 0, 0.02, width, height)
        add_box(0, -hw + 0.01, 0, length, 0.02, height)
        for z in np.linspace(0.05, height - 0.02, 5):
            add_box(0, 0, z - 0.02, length - 0.04, width, z)
    elif cls == "bin":
        out.append(_cylinder(min(length, width) / 2.0, height))
    elif cls == "lamp":
        out.append(_cylinder(0.15, 0.03))
        v, t = _cylinder(0.015, height - 0.2)
        out.append((v + [0, 0, 0.03], t))
        v, t = _cylinder(min(length, width) / 2.0, 0.25)
        out.append((v + [0, 0, height - 0.25], t))
    elif cls == "pole":
        out.append(_cylinder(min(length, width) / 2.0, height))
    elif cls == "person":
        leg_h = height * 0.47
        for sy in (-1, 1):
            add_box(0, sy * width * 0.22, 0, width * 0.5, width * 0.35, leg_h)
        add_box(0, 0, leg_h, width * 0.6, length, height * 0.83)
        v, t = _sphere(height * 0.065)
        out.append((v + [0, 0, height * 0.92], t))
    else:  # pragma: no cover - the loader only accepts known classes
        add_box(0, 0, 0, length, width, height)
    return out


def object_parts(obj: SceneObject, index: int) -> Part:
    """The mesh of one object, placed in the world."""
    v, t = _merge(_object_pieces(obj))
    v = v @ _rot_z(obj.yaw).T + [obj.position[0], obj.position[1], obj.elevation]
    return Part(v, t, obj.cls, f"object-{index}")


# ---------------------------------------------------------------------------------------------
# The floor

def _along(feature: FloorFeature, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    """Distance along a region feature's direction from its upstream edge, and its length."""
    assert feature.region is not None           # a region feature: stairs down, step, ramp
    x0, y0, x1, y1 = feature.region
    d = int(round(feature.direction)) % 360
    return {0: (x - x0, x1 - x0), 90: (y - y0, y1 - y0), 180: (x1 - x, x1 - x0),
            270: (y1 - y, y1 - y0)}[d]


def surface_height(feature: FloorFeature | None, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Height of the floor surface of ``feature`` (None: the main floor) at ``x, y``."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if feature is None:
        return np.zeros(np.broadcast(x, y).shape)
    if feature.type == "step":
        return np.full(np.broadcast(x, y).shape, feature.height)
    if feature.type == "drop_off":
        return np.full(np.broadcast(x, y).shape, -feature.depth)
    s, length = _along(feature, x, y)
    if feature.type == "ramp":
        return -feature.drop * np.clip(s / length, 0.0, 1.0)
    # stairs down: tread k (1..steps) at -k * rise, the rest of the region at the bottom
    k = np.minimum(np.floor(np.maximum(s, 0.0) / feature.run + 1e-9) + 1, feature.steps)
    return -k * feature.rise


FLOOR_LABEL = {"step": "step", "drop_off": "floor", "ramp": "ramp", "stairs_down": "stairs"}


def floor_bounds(scene: Scene) -> tuple[float, float, float, float]:
    """The rectangle of ground that the floor covers: the room and 6 m around, or the ground."""
    if scene.room is not None:
        xs = [p[0] for p in scene.room.outline]
        ys = [p[1] for p in scene.room.outline]
        m = 6.0
        return min(xs) - m, min(ys) - m, max(xs) + m, max(ys) + m
    px, py = scene.scanner.position
    g = scene.ground
    return px - g, py - g, px + g, py + g


def floor_parts(scene: Scene) -> list[Part]:
    """The floor and its region features as labelled meshes (one per label)."""
    bx0, by0, bx1, by1 = floor_bounds(scene)
    feats = [f for f in scene.floor if f.region is not None]
    xs, ys = {bx0, bx1}, {by0, by1}
    f: FloorFeature | None
    for f in feats:
        assert f.region is not None
        x0, y0, x1, y1 = f.region
        xs.update((min(max(x0, bx0), bx1), min(max(x1, bx0), bx1)))
        ys.update((min(max(y0, by0), by1), min(max(y1, by0), by1)))
        if f.type == "stairs_down":
            d = int(round(f.direction)) % 360
            for k in range(1, f.steps):
                off = k * f.run
                {0: xs.add, 180: xs.add, 90: ys.add, 270: ys.add}[d](
                    {0: x0 + off, 180: x1 - off, 90: y0 + off, 270: y1 - off}[d])
    gx, gy = np.array(sorted(xs)), np.array(sorted(ys))
    cx, cy = (gx[:-1] + gx[1:]) / 2.0, (gy[:-1] + gy[1:]) / 2.0
    nx, ny = len(cx), len(cy)
    owner = np.full((nx, ny), -1, dtype=np.int64)
    for k, f in enumerate(feats):
        assert f.region is not None
        x0, y0, x1, y1 = f.region
        inside = ((cx[:, None] > x0) & (cx[:, None] < x1) & (cy[None, :] > y0)
                  & (cy[None, :] < y1))
        owner[inside] = k  # later features win (a ramp inside a kerb's drop-off)

    # corner heights of every cell: z[i, j, a, b] at (gx[i + a], gy[j + b])
    z = np.zeros((nx, ny, 2, 2))
    for k in range(-1, len(feats)):
        sel = owner == k
        if not sel.any():
            continue
        ii, jj = np.nonzero(sel)
        f = feats[k] if k >= 0 else None
        for a in (0, 1):
            for b in (0, 1):
                if f is not None and f.type == "stairs_down":
                    h = surface_height(f, cx[ii], cy[jj])   # flat treads: the cell's centre
                else:
                    h = surface_height(f, gx[ii + a], gy[jj + b])
                z[ii, jj, a, b] = h
    labels = np.array(["floor"] + [FLOOR_LABEL[f.type] for f in feats])
    cell_label = labels[owner + 1]

    pieces: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for i in range(nx):
        for j in range(ny):
            p = [np.array([gx[i + a], gy[j + b], z[i, j, a, b]]) for a, b in
                 ((0, 0), (1, 0), (1, 1), (0, 1))]
            pieces.setdefault(str(cell_label[i, j]), []).append(quad(*p))

    def face_label(la: str, lb: str, za: float, zb: float) -> str:
        if la == "floor":
            return lb
        if lb == "floor":
            return la
        return la if za < zb else lb

    for i in range(nx):
        for j in range(ny):
            for di, dj in ((1, 0), (0, 1)):
                i2, j2 = i + di, j + dj
                if i2 >= nx or j2 >= ny:
                    continue
                if di:   # shared edge x = gx[i + 1], y from gy[j] to gy[j + 1]
                    za = (z[i, j, 1, 0], z[i, j, 1, 1])
                    zb = (z[i2, j2, 0, 0], z[i2, j2, 0, 1])
                    e0 = (gx[i + 1], gy[j])
                    e1 = (gx[i + 1], gy[j + 1])
                else:    # shared edge y = gy[j + 1], x from gx[i] to gx[i + 1]
                    za = (z[i, j, 0, 1], z[i, j, 1, 1])
                    zb = (z[i2, j2, 0, 0], z[i2, j2, 1, 0])
                    e0 = (gx[i], gy[j + 1])
                    e1 = (gx[i + 1], gy[j + 1])
                if max(abs(za[0] - zb[0]), abs(za[1] - zb[1])) < 1e-6:
                    continue
                lab = face_label(str(cell_label[i, j]), str(cell_label[i2, j2]),
                                 min(za), min(zb))
                pieces.setdefault(lab, []).append(quad(
                    np.array([*e0, za[0]]), np.array([*e1, za[1]]),
                    np.array([*e1, zb[1]]), np.array([*e0, zb[0]])))
    return [Part(*_merge(p), label, f"floor-{label}") for label, p in pieces.items()]


def stairs_up_part(f: FloorFeature, index: int) -> Part:
    """A flight of stairs going up: one box per step, from the floor to its tread."""
    assert f.start is not None                  # the loader requires it for stairs up
    sx, sy = f.start
    u = np.array([math.cos(math.radians(f.direction)), math.sin(math.radians(f.direction))])
    pieces = []
    for k in range(1, f.steps + 1):
        mid = (np.array([sx, sy]) + u * (k - 0.5) * f.run)
        top = k * f.rise
        pieces.append(box((mid[0], mid[1], top / 2.0), (f.run, f.width, top), f.direction))
    v, t = _merge(pieces)
    return Part(v, t, "stairs", f"stairs-up-{index}")


def cable_part(f: FloorFeature, index: int) -> Part:
    """A cable lying on the floor: a thin square bar from ``from`` to ``to``."""
    a, b = np.array(f.from_), np.array(f.to)
    mid = (a + b) / 2.0
    length = float(np.linalg.norm(b - a))
    yaw = math.degrees(math.atan2(*(b - a)[::-1]))
    v, t = box((mid[0], mid[1], f.diameter / 2.0), (length, f.diameter, f.diameter), yaw)
    return Part(v, t, "cable", f"cable-{index}")


# ---------------------------------------------------------------------------------------------
# The room: walls with their openings, doors, window frames, the ceiling

def wall_frame(scene: Scene, wall: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Start, unit direction, outward normal and length of wall ``wall`` (its inner face)."""
    assert scene.room is not None               # only a scene with a room has walls
    outline = scene.room.outline
    a = np.array(outline[wall], dtype=np.float64)
    b = np.array(outline[(wall + 1) % len(outline)], dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    u = (b - a) / length
    return a, u, np.array([u[1], -u[0]]), length


def room_parts(scene: Scene) -> list[Part]:
    """Wall pieces around the openings, door leaves, window frames and the ceiling."""
    room = scene.room
    if room is None:
        return []
    t, height, n = room.wall_thickness, room.height, len(room.outline)
    parts: list[Part] = []
    for w in range(n):
        a, u, out, length = wall_frame(scene, w)
        _, u_prev, _, _ = wall_frame(scene, (w - 1) % n)
        _, u_next, _, _ = wall_frame(scene, (w + 1) % n)
        # extend into the corner's wall slab at convex corners only (a left turn)
        ext0 = t if u_prev[0] * u[1] - u_prev[1] * u[0] > 0 else 0.0
        ext1 = t if u[0] * u_next[1] - u[1] * u_next[0] > 0 else 0.0
        ops = sorted((o for o in scene.openings if o.wall == w), key=lambda o: o.at)
        pieces: list[tuple[np.ndarray, np.ndarray]] = []
        cursor = -ext0

        def piece(s0: float, s1: float, z0: float, z1: float, a=a, u=u, out=out,
                  pieces=pieces) -> None:
            if s1 - s0 < 1e-6 or z1 - z0 < 1e-6:
                return
            mid = a + u * (s0 + s1) / 2.0 + out * t / 2.0
            pieces.append(box((mid[0], mid[1], (z0 + z1) / 2.0), (s1 - s0, t, z1 - z0),
                              math.degrees(math.atan2(u[1], u[0]))))

        for o in ops:
            s0, s1 = o.at - o.width / 2.0, o.at + o.width / 2.0
            piece(cursor, s0, 0.0, height)
            if o.type == "door":
                piece(s0, s1, o.height, height)
            else:
                piece(s0, s1, 0.0, o.sill)
                piece(s0, s1, o.top, height)
            cursor = s1
        piece(cursor, length + ext1, 0.0, height)
        parts.append(Part(*_merge(pieces), "wall", f"wall-{w}"))
        for k, o in enumerate(ops):
            parts.append(_opening_part(o, a, u, out, t, f"{o.type}-{w}-{k}"))
            if o.type == "window":
                mid = a + u * o.at + out * t / 2.0
                v, tri = box((mid[0], mid[1], (o.sill + o.top) / 2.0),
                             (o.width - 0.1, 0.01, o.top - o.sill - 0.1),
                             math.degrees(math.atan2(u[1], u[0])))
                parts.append(Part(v, tri, "window", f"pane-{w}-{k}", glass=True))
    if room.ceiling:
        xs = [p[0] for p in room.outline]
        ys = [p[1] for p in room.outline]
        c = ((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, height + 0.05)
        v, tri = box(c, (max(xs) - min(xs) + 2 * t, max(ys) - min(ys) + 2 * t, 0.1))
        parts.append(Part(v, tri, "ceiling", "ceiling"))
    return parts


def _opening_part(o, a: np.ndarray, u: np.ndarray, out: np.ndarray, t: float,
                  instance: str) -> Part:
    yaw = math.degrees(math.atan2(u[1], u[0]))
    s0, s1 = o.at - o.width / 2.0, o.at + o.width / 2.0
    if o.type == "door":
        leaf = 0.04
        if o.state == "closed":
            mid = a + u * o.at + out * t / 2.0
            v, tri = box((mid[0], mid[1], o.height / 2.0), (o.width - 0.01, leaf, o.height - 0.01),
                         yaw)
        elif o.angle is None:
            side = -1.0 if o.swing == "into" else 1.0
            hinge = a + u * (s0 + leaf / 2.0) + out * (t if side > 0 else 0.0)
            mid = hinge + out * side * (o.width / 2.0 + 0.01)
            v, tri = box((mid[0], mid[1], o.height / 2.0), (leaf, o.width - 0.02, o.height - 0.01),
                         yaw)
        else:   # a leaf at any angle about its hinge at the opening's start
            side = -1.0 if o.swing == "into" else 1.0
            th = math.radians(o.angle)
            d = math.cos(th) * u + math.sin(th) * side * out
            hinge = a + u * (s0 + 0.01) + out * (t if side > 0 else 0.0)
            mid = hinge + d * (o.width - 0.02) / 2.0 + side * out * leaf / 2.0
            v, tri = box((mid[0], mid[1], o.height / 2.0), (o.width - 0.02, leaf, o.height - 0.01),
                         math.degrees(math.atan2(d[1], d[0])))
        return Part(v, tri, "door", instance, glass=o.glass)
    # a window: glass returns nothing; its frame does
    bar, depth = 0.05, 0.06
    mid_s = (s0 + s1) / 2.0
    pieces = []
    for s, z, sx, sz in ((mid_s, o.sill + bar / 2, o.width, bar),
                         (mid_s, o.top - bar / 2, o.width, bar),
                         (s0 + bar / 2, (o.sill + o.top) / 2, bar, o.top - o.sill),
                         (s1 - bar / 2, (o.sill + o.top) / 2, bar, o.top - o.sill)):
        c = a + u * s + out * t / 2.0
        pieces.append(box((c[0], c[1], z), (sx, depth, sz), yaw))
    return Part(*_merge(pieces), "window", instance)


def scene_parts(scene: Scene) -> list[Part]:
    """Every labelled mesh of the scene."""
    parts = floor_parts(scene) + room_parts(scene)
    for k, f in enumerate(scene.floor):
        if f.type == "stairs_up":
            parts.append(stairs_up_part(f, k))
        elif f.type == "cable":
            parts.append(cable_part(f, k))
    parts += [object_parts(o, k) for k, o in enumerate(scene.objects)]
    for k, e in enumerate(scene.extra):
        v, t = box(e.center, e.size, e.yaw)
        parts.append(Part(v, t, e.label, f"extra-{k}"))
    return parts
