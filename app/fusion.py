"""Successive scans fused into one map of the world, with item ids stable across rescans.

Pure logic over scene models (``scene-model.md``): no speech, no UI, no hardware. Each scan is
handed in with the pose it was taken from (:class:`Pose`: where the user stood and faced in
world coordinates; a simulated scene's walking steps give it exactly, a real scan's comes
from :func:`register_clouds`, Open3D's point-to-plane ICP on the two clouds). Every item is
tracked in the world frame:

- an item of the same kind near the place of a tracked one is that one (:data:`SAME_M`; a
  person may have walked further, :data:`MOVER_GATE_M`), so it keeps its id (``door-2``):
  the ids of the first scan are kept as they are, a new thing gets the next free number of
  its kind, and a number is never given twice;
- what the user has walked past stays in the map (remembered), with its place said from where
  the user stands now: :meth:`FusedMap.model_at`;
- a change is reported once (:class:`Change`): a thing seen on :data:`CONFIRM_SCANS` scans
  that was not there before is *new* (an urgent hazard at once), a thing whose place the
  latest scan saw clearly (its floor-map cell seen, within :data:`GONE_WITHIN_M`) but which it
  did not show, :data:`GONE_MISSES` scans in a row, is *gone*, and a person who walked more
  than :data:`MOVED_M` has *moved*. A thing seen on one scan only (the first one too) and then
  not again is dropped silently (noise), walls are never said (:data:`SILENT_KINDS`), and
  nothing is reported when nothing changed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from app.analysis.geometry2d import bearing_deg, nearest_on_segment
from app.vocabulary import FAMILY

KINDS = ("hazard", "door", "window", "wall", "object")
"""The kinds of item tracked, each under the model's key ``kind + "s"``."""
SAME_M = 0.6
"""An item this near (metres, world frame) the place of a tracked one of its kind is that one."""
HAZARD_REGION_SAME_M = 1.0
"""The same for a hazard with a region (stairs, a drop edge): its place is its region's centre,
which moves more between viewpoints than a point does."""
WALL_SAME_M = 0.4
"""A wall segment whose middle lies this near the line of a tracked wall (and within
:data:`WALL_SAME_DEG` of its direction, overlapping it) is that wall."""
WALL_SAME_DEG = 15.0
MOVER_CLASSES = ("person",)
"""Object classes that move by themselves."""
MOVER_GATE_M = 2.0
"""A person this near the last place of a tracked person between two scans is that person."""
MOVED_M = 0.5
"""A person who moved further than this since it was last said has *moved*."""
CONFIRM_SCANS = 2
"""Scans that must show a new thing before it is said as new (an urgent hazard: one)."""
GONE_MISSES = 2
"""Scans in a row that must miss a thing whose place they saw before it is said as gone."""
GONE_WITHIN_M = 5.0
"""Only a place this near the user counts as clearly seen for :data:`GONE_MISSES`."""
SILENT_KINDS = ("wall",)
"""Kinds tracked (their ids kept) but never said as new or gone: a wall seen in more or
fewer pieces from another place is the same structure."""

Item = dict[str, Any]
ChangeKind = Literal["new", "gone", "moved"]
POINT_KEYS = ("center", "position", "start", "end")


@dataclass(frozen=True)
class Pose:
    """Where the user stands and faces: world ``x``, ``y`` (metres) and ``heading``
    (degrees, counter-clockwise from the world's x axis)."""

    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0

    def _rot(self) -> np.ndarray:
        h = math.radians(self.heading)
        return np.array([[math.cos(h), -math.sin(h)], [math.sin(h), math.cos(h)]])

    def to_world(self, pts: Any) -> np.ndarray:
        """User-frame floor points ``(N, 2)`` (or one point) in world coordinates."""
        p = np.asarray(pts, dtype=np.float64)
        return p @ self._rot().T + np.array([self.x, self.y])

    def to_user(self, pts: Any) -> np.ndarray:
        """World points ``(N, 2)`` (or one point) in this pose's user frame."""
        p = np.asarray(pts, dtype=np.float64)
        return (p - np.array([self.x, self.y])) @ self._rot()


@dataclass
class Track:
    """One physical thing followed across scans.

    Attributes:
        id: its stable id (``object-3``).
        kind: ``hazard``, ``door``, ``window``, ``wall`` or ``object``.
        item: the item as last measured, in the user frame of ``pose`` (its ``id`` replaced).
        pose: where the user stood for that scan.
        place: its place in world coordinates (what matching compares).
        hits: scans that showed it.
        misses: scans in a row that saw its place and did not show it.
        said_at: for a person, the world place where it was last said.
        confirmed: it is part of the map (seen on enough scans, or on the first).
    """

    id: str
    kind: str
    item: Item
    pose: Pose
    place: np.ndarray
    hits: int = 1
    misses: int = 0
    said_at: np.ndarray | None = None
    confirmed: bool = False
    last_update: int = 0


@dataclass(frozen=True)
class Change:
    """One change to announce: ``what`` (new, gone, moved), the ``kind`` and the item, in the
    user frame of the scan that showed the change, with its stable id."""

    what: ChangeKind
    kind: str
    item: Item


def _round2(p: np.ndarray) -> list[float]:
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


def _xy(v: Any) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)[:2]


def reproject(item: Mapping[str, Any], kind: str, src: Pose, dst: Pose) -> Item:
    """An item measured from ``src`` as seen from ``dst``: its points moved between the two
    user frames, ``distance`` and ``bearing_deg`` said again from ``dst`` (a wall's from its
    segment, anything else's from the nearest point measured)."""
    out = dict(item)
    if src == dst:
        return out

    def move(p: Any) -> np.ndarray:
        return dst.to_user(src.to_world(_xy(p)))

    for key in POINT_KEYS:
        if item.get(key) is not None:
            out[key] = _round2(move(item[key]))
    region = item.get("region")
    if region:
        out["region"] = [_round2(q) for q in dst.to_user(src.to_world(
            np.asarray(region, dtype=np.float64)[:, :2]))]
    if kind == "wall" and "start" in out and "end" in out:
        near = nearest_on_segment(_xy(out["start"]), _xy(out["end"]))
    elif isinstance(item.get("distance"), int | float) and \
            isinstance(item.get("bearing_deg"), int | float):
        d, b = float(item["distance"]), math.radians(float(item["bearing_deg"]))
        near = move((d * math.cos(b), d * math.sin(b)))
    else:
        ref = out.get("position") or out.get("center")
        if ref is None:
            return out
        near = _xy(ref)
    out["distance"] = round(float(np.hypot(*near)), 3)
    out["bearing_deg"] = round(bearing_deg(float(near[0]), float(near[1])), 1)
    return out


def _place(item: Mapping[str, Any], kind: str, pose: Pose) -> np.ndarray:
    """Where an item is, in world coordinates: a hazard's region centre (else its position),
    a wall's middle, anything else's centre."""
    if kind == "wall":
        p = (_xy(item["start"]) + _xy(item["end"])) / 2.0
    elif kind == "hazard" and len(item.get("region") or ()) >= 3:
        p = np.asarray(item["region"], dtype=np.float64)[:, :2].mean(axis=0)
    else:
        ref = item.get("position") if kind == "hazard" else item.get("center")
        p = _xy(ref if ref is not None else (0.0, 0.0))
    return pose.to_world(p)


def _label(item: Mapping[str, Any], kind: str) -> str:
    if kind == "hazard":
        return FAMILY.get(str(item.get("type")), str(item.get("type")))
    return kind


def _is_mover(item: Mapping[str, Any]) -> bool:
    return item.get("class") in MOVER_CLASSES


def _wall_cost(track: Track, item: Mapping[str, Any], pose: Pose) -> float:
    """How far a new wall segment is from a tracked wall (inf: not the same wall)."""
    a0 = track.pose.to_world(_xy(track.item["start"]))
    a1 = track.pose.to_world(_xy(track.item["end"]))
    b0, b1 = pose.to_world(_xy(item["start"])), pose.to_world(_xy(item["end"]))
    da, db = a1 - a0, b1 - b0
    la, lb = float(np.hypot(*da)), float(np.hypot(*db))
    if la < 1e-6 or lb < 1e-6:
        return math.inf
    ua = da / la
    cos = abs(float(ua @ db)) / lb
    if cos < math.cos(math.radians(WALL_SAME_DEG)):
        return math.inf
    mid = (b0 + b1) / 2.0
    normal = np.array([-ua[1], ua[0]])
    off = abs(float((mid - a0) @ normal))
    t0, t1 = sorted((float((b0 - a0) @ ua), float((b1 - a0) @ ua)))
    overlap = min(t1, la) - max(t0, 0.0)
    if off > WALL_SAME_M or overlap < -0.5:
        return math.inf
    return off


class FusedMap:
    """The map of everything the scans have shown, in the world frame, item by item.

    Feed it each analysed scan with its pose (:meth:`update`); ask it for the model as seen
    from any pose (:meth:`model_at`). Deterministic: the same scans give the same ids and
    changes.
    """

    def __init__(self) -> None:
        self.tracks: list[Track] = []
        self.latest: dict[str, Any] | None = None
        self.latest_pose = Pose()
        self.updates = 0
        self._numbers: dict[str, int] = {}

    # -- ids ---------------------------------------------------------------------------

    def _take_id(self, item: Mapping[str, Any], kind: str) -> str:
        """The item's own id when it is still free (the first scan's ids are kept), else
        the next number of its prefix (``object-10``); no number is given twice."""
        own = str(item.get("id") or f"{kind}-0")
        prefix, _, number = own.rpartition("-")
        prefix = prefix or kind
        used = {t.id for t in self.tracks}
        if self.updates == 0 and number.isdigit() and own not in used:
            self._numbers[prefix] = max(self._numbers.get(prefix, 0), int(number))
            return own
        n = self._numbers.get(prefix, 0) + 1
        while f"{prefix}-{n}" in used:
            n += 1
        self._numbers[prefix] = n
        return f"{prefix}-{n}"

    # -- fusing ------------------------------------------------------------------------

    def _match(self, kind: str, items: list[Item], pose: Pose) -> dict[int, Track]:
        """Item index -> the track it is (nearest pairs first, each track once)."""
        tracks = [t for t in self.tracks if t.kind == kind]
        if not tracks or not items:
            return {}
        pairs: list[tuple[float, int, int]] = []
        for i, item in enumerate(items):
            place = _place(item, kind, pose)
            for j, t in enumerate(tracks):
                if kind == "wall":
                    cost = _wall_cost(t, item, pose)
                    if math.isfinite(cost):
                        pairs.append((cost, i, j))
                    continue
                if _label(item, kind) != _label(t.item, kind):
                    continue
                d = float(np.hypot(*(place - t.place)))
                if kind == "hazard" and (len(item.get("region") or ()) >= 3
                                         or len(t.item.get("region") or ()) >= 3):
                    gate = HAZARD_REGION_SAME_M
                elif kind == "object" and _is_mover(item) and _is_mover(t.item):
                    gate = MOVER_GATE_M
                else:
                    gate = SAME_M
                if d < gate:
                    pairs.append((d, i, j))
        pairs.sort()
        out: dict[int, Track] = {}
        taken: set[int] = set()
        for _, i, j in pairs:
            if i in out or j in taken:
                continue
            out[i] = tracks[j]
            taken.add(j)
        return out

    def update(self, model: Mapping[str, Any], pose: Pose) -> list[Change]:
        """Fuse one analysed scan taken from ``pose``.

        Args:
            model: the scan's scene model (user frame of ``pose``).
            pose: where the user stood and faced for the scan.

        Returns:
            The changes to say, hazards first (urgent first), then doors, objects, windows
            and walls; none on the first scan (the scan's own summary says it all).
        """
        first = self.updates == 0
        seen_cell = _seen_test(model)
        changes: list[Change] = []
        wall_ids: dict[str, str] = {}
        matched: set[int] = set()
        fresh: list[tuple[str, Item]] = []
        for kind in ("wall", *[k for k in KINDS if k != "wall"]):
            items = [dict(i) for i in model.get(kind + "s") or ()]
            if kind in ("door", "window"):
                for it in items:
                    if it.get("wall") in wall_ids:
                        it["wall"] = wall_ids[str(it["wall"])]
            found = self._match(kind, items, pose)
            for i, item in enumerate(items):
                track = found.get(i)
                if track is None:
                    fresh.append((kind, item))
                    continue
                old_id = str(item.get("id"))
                item["id"] = track.id
                if kind == "wall":
                    wall_ids[old_id] = track.id
                place = _place(item, kind, pose)
                if track.said_at is not None and track.confirmed and _is_mover(item) and \
                        float(np.hypot(*(place - track.said_at))) > MOVED_M:
                    changes.append(Change("moved", kind, item))
                    track.said_at = place
                track.item, track.pose, track.place = item, pose, place
                track.hits += 1
                track.misses = 0
                track.last_update = self.updates
                matched.add(id(track))
                if not track.confirmed and (track.hits >= CONFIRM_SCANS):
                    track.confirmed = True
                    if kind not in SILENT_KINDS:
                        changes.append(Change("new", kind, item))
        for kind, item in fresh:
            old_id = str(item.get("id"))
            track = Track(self._take_id(item, kind), kind, item, pose, _place(item, kind, pose),
                          last_update=self.updates)
            item["id"] = track.id
            if kind == "wall":
                wall_ids[old_id] = track.id
            if _is_mover(item):
                track.said_at = track.place
            urgent = kind == "hazard" and item.get("severity") == "urgent"
            track.confirmed = first or urgent or CONFIRM_SCANS <= 1
            if track.confirmed and not first and kind not in SILENT_KINDS:
                changes.append(Change("new", kind, item))
            self.tracks.append(track)
            matched.add(id(track))
        for kind, item in fresh:   # doors and windows in a wall that was new this scan
            if kind in ("door", "window") and item.get("wall") in wall_ids:
                item["wall"] = wall_ids[str(item["wall"])]
        keep: list[Track] = []
        for t in self.tracks:
            if id(t) in matched:
                keep.append(t)
                continue
            here = pose.to_user(t.place)
            if float(np.hypot(*here)) <= GONE_WITHIN_M and seen_cell(here):
                t.misses += 1
            if not t.confirmed and t.misses >= 1:
                continue                        # seen once, then not where it was: noise
            if t.misses >= GONE_MISSES:
                if t.hits >= CONFIRM_SCANS and t.kind not in SILENT_KINDS:
                    changes.append(Change("gone", t.kind,
                                          reproject(t.item, t.kind, t.pose, pose)))
                continue                        # (a thing only the first scan showed: noise)
            keep.append(t)
        self.tracks = keep
        self.latest, self.latest_pose = dict(model), pose
        self.updates += 1
        return _ordered(changes)

    # -- the fused model ---------------------------------------------------------------

    def items_at(self, kind: str, pose: Pose, *, remembered: bool = True) -> list[Item]:
        """The tracked items of one kind as seen from ``pose`` (``remembered``: also those
        the latest scan did not show; else only those it showed)."""
        out = []
        for t in self.tracks:
            if t.kind != kind:
                continue
            fresh = t.last_update == self.updates - 1
            if not (fresh or (remembered and t.confirmed)):
                continue
            out.append(reproject(t.item, kind, t.pose, pose))
        return out

    def model_at(self, pose: Pose, *, remembered: bool = True) -> dict[str, Any] | None:
        """The latest scan's model as seen from ``pose``, its items those of the map with their
        stable ids (``remembered``: with what earlier scans showed and this one did not),
        and its floor map moved to ``pose`` (cells outside the latest scan's map unknown).

        Returns:
            A scene model, or None before the first scan.
        """
        if self.latest is None:
            return None
        out = dict(self.latest)
        for kind in KINDS:
            out[kind + "s"] = self.items_at(kind, pose, remembered=remembered)
        grid = self.latest.get("grid")
        if grid and pose != self.latest_pose:
            out["grid"] = move_grid(grid, self.latest_pose, pose)
        return out


def _ordered(changes: Iterable[Change]) -> list[Change]:
    order = {"hazard": 0, "door": 1, "object": 2, "window": 3, "wall": 4}
    sev = {"urgent": 0, "warning": 1, "info": 2}
    return sorted(changes, key=lambda c: (order.get(c.kind, 5),
                                          sev.get(str(c.item.get("severity")), 1),
                                          float(c.item.get("distance") or 0.0)))


def _seen_test(model: Mapping[str, Any]) -> Callable[[np.ndarray], bool]:
    """Whether the model's floor map saw a user-frame point (its cell not ``?``)."""
    grid = model.get("grid")
    if not grid or not grid.get("rows"):
        return lambda _p: False
    res = float(grid["resolution"])
    ox, oy = float(grid["origin"][0]), float(grid["origin"][1])
    rows = grid["rows"]

    def seen(p: np.ndarray) -> bool:
        c, r = int(math.floor((p[0] - ox) / res)), int(math.floor((p[1] - oy) / res))
        if not (0 <= r < len(rows) and 0 <= c < len(rows[r])):
            return False
        return rows[r][c] != "?"
    return seen


def move_grid(grid: Mapping[str, Any], src: Pose, dst: Pose) -> dict[str, Any]:
    """A floor map (``scene-model.md`` ``grid``) measured from ``src`` as seen from ``dst``:
    the same resolution over the box that holds it in the new frame, each cell taking the code
    of the old cell under its centre (``?`` where there is none)."""
    res = float(grid["resolution"])
    rows = grid["rows"]
    codes = np.array([np.frombuffer(r.encode("ascii"), dtype=np.uint8) for r in rows])
    h, w = codes.shape
    ox, oy = float(grid["origin"][0]), float(grid["origin"][1])
    corners = np.array([[ox, oy], [ox + w * res, oy], [ox, oy + h * res],
                        [ox + w * res, oy + h * res]])
    box = dst.to_user(src.to_world(corners))
    lo = np.floor(box.min(axis=0) / res) * res
    hi = np.ceil(box.max(axis=0) / res) * res
    nw, nh = int(round((hi[0] - lo[0]) / res)), int(round((hi[1] - lo[1]) / res))
    cx = lo[0] + (np.arange(nw) + 0.5) * res
    cy = lo[1] + (np.arange(nh) + 0.5) * res
    gx, gy = np.meshgrid(cx, cy)
    old = src.to_user(dst.to_world(np.stack([gx.ravel(), gy.ravel()], axis=1)))
    col = np.floor((old[:, 0] - ox) / res).astype(np.int64)
    row = np.floor((old[:, 1] - oy) / res).astype(np.int64)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    out = np.full(len(old), ord("?"), dtype=np.uint8)
    out[inside] = codes[row[inside], col[inside]]
    return {**grid, "origin": [round(float(lo[0]), 3), round(float(lo[1]), 3)],
            "rows": [r.tobytes().decode("ascii") for r in out.reshape(nh, nw)]}


# -- registration of real scans ---------------------------------------------------------


@dataclass(frozen=True)
class Registration:
    """How a scan lies against the one before: the ``pose`` of the new scan in the old scan's
    user frame, the ICP ``fitness`` (share of points matched) and ``rmse`` (metres)."""

    pose: Pose
    fitness: float
    rmse: float


@dataclass(frozen=True)
class IcpSettings:
    """Point-to-plane ICP on two clouds: voxel size, the largest correspondence distance,
    the iterations, and the normals' search radius (metres)."""

    voxel_m: float = 0.1
    max_distance_m: float = 0.5
    iterations: int = 40
    normal_radius_m: float = 0.3


def register_clouds(previous: np.ndarray, current: np.ndarray, guess: Pose | None = None,
                    settings: IcpSettings | None = None) -> Registration:
    """Register a scan's cloud to the one before it (Open3D point-to-plane ICP).

    Both clouds are user-frame points ``(N, 3)`` (floor at z = 0, x ahead), so the floor and
    the walls dominate the fit; the result is kept to the floor plane (x, y and the heading),
    as the user walks on it. Deterministic: voxel downsampling and ICP draw nothing at random
    (the result is rounded to a tenth of a millimetre and a thousandth of a degree).

    Args:
        previous: the earlier scan's points.
        current: the new scan's points.
        guess: the new scan's pose in the earlier one's frame to start from (the last step).
        settings: the ICP's settings.

    Returns:
        The new scan's pose in the earlier scan's user frame.
    """
    import open3d as o3d

    s = settings or IcpSettings()

    def cloud(pts: np.ndarray) -> Any:
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(
            np.asarray(pts, dtype=np.float64)))
        pc = pc.voxel_down_sample(s.voxel_m)
        pc.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(
            radius=s.normal_radius_m, max_nn=30))
        return pc

    guess = guess or Pose()
    src, dst = cloud(current), cloud(previous)
    h = math.radians(guess.heading)
    init = np.eye(4)
    init[:2, :2] = [[math.cos(h), -math.sin(h)], [math.sin(h), math.cos(h)]]
    init[:2, 3] = [guess.x, guess.y]
    result = o3d.pipelines.registration.registration_icp(
        src, dst, s.max_distance_m, init,
        o3d.pipelines.registration.TransformationEstimationPointToPlane(),
        o3d.pipelines.registration.ICPConvergenceCriteria(max_iteration=s.iterations))
    t = np.asarray(result.transformation)
    heading = math.degrees(math.atan2(t[1, 0], t[0, 0]))
    # rounded: Open3D's threads may sum in another order (the last bits of the error)
    return Registration(Pose(round(float(t[0, 3]), 4), round(float(t[1, 3]), 4),
                             round(heading, 3)),
                        round(float(result.fitness), 4), round(float(result.inlier_rmse), 5))


def user_points(points: np.ndarray, model: Mapping[str, Any]) -> np.ndarray | None:
    """A sensor-frame cloud in its model's user frame (``scene-model.md``: origin on the floor
    below the scanner, z up the floor normal, x the scanner's forward on the floor); None
    when the model found no floor."""
    floor = model.get("floor")
    if not floor:
        return None
    n = np.asarray(floor["normal_sensor"], dtype=np.float64)
    n = n / np.linalg.norm(n)
    d = float(floor["offset_sensor"])
    x = np.array([1.0, 0.0, 0.0]) - n[0] * n
    x = x / np.linalg.norm(x)
    y = np.cross(n, x)
    rot = np.stack([x, y, n])
    return (np.asarray(points, dtype=np.float64) + d * n) @ rot.T


__all__ = ["Change", "FusedMap", "IcpSettings", "Pose", "Registration", "Track", "move_grid",
           "register_clouds", "reproject", "user_points"]
