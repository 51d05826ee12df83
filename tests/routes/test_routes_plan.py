"""Routes on the floor map: real scenes (clearance, hazards, a simulated walk) and synthetic
maps (gaps, unknown and hazard cells, the start area)."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import subprocess
import sys

import numpy as np
import pytest

from app.config import ROOT, RoutesConfig, load_config
from app.phrasing.phrases import Phraser
from app.routes import FloorMap, Planner, Pose, Route, describe_route, next_instruction
from app.routes.floormap import OBSTACLE

SCENES = ("seminar_room", "stairwell_down", "stairs_up", "corridor_doors", "outdoor_kerb",
          "living_room", "office", "two_rooms", "table_edge")
KINDS = ("doors", "objects", "walls", "hazards")


@functools.cache
def model(scene: str) -> dict:
    from app.sources import acquire
    from app.understanding import understand

    cfg = load_config()
    scan = acquire(str(ROOT / "scenes" / f"{scene}.yaml"), cfg)
    return understand(scan.points, cfg.analysis, source=scan.source).model


@functools.cache
def planner(scene: str) -> Planner:
    p = Planner.from_model(model(scene), load_config().routes)
    assert p is not None
    return p


def samples(route: Route, step: float = 0.02) -> np.ndarray:
    pts = []
    for leg in route.legs:
        n = max(2, int(math.ceil(leg.length_m / step)) + 1)
        t = np.linspace(0, 1, n)[:, None]
        pts.append(np.asarray(leg.start) + t * (np.asarray(leg.end) - np.asarray(leg.start)))
    return np.concatenate(pts)


def in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), dtype=bool)
    for i in range(len(poly)):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % len(poly)]
        if y0 == y1:
            continue
        crosses = (y0 > y) != (y1 > y)
        inside ^= crosses & (x < (x1 - x0) * (y - y0) / (y1 - y0) + x0)
    return inside


def check_route(route: Route, m: dict, cfg: RoutesConfig) -> None:
    floor_map = FloorMap.from_model(m)
    pts = samples(route)
    outside_start = np.hypot(pts[:, 0], pts[:, 1]) > cfg.start_radius_m
    obstacles = floor_map.points_of(OBSTACLE)
    if len(obstacles) and outside_start.any():
        p = pts[outside_start]
        d = np.sqrt(((p[:, None, :] - obstacles[None, :, :]) ** 2).sum(-1)).min(axis=1)
        assert d.min() >= route.clearance_m - 1e-6, (route, float(d.min()))
    if not route.through_hazard:
        for hazard in m["hazards"]:
            poly = np.asarray(hazard["region"], dtype=float)
            if len(poly) >= 3:  # the user may already stand in one: the start area is exempt
                assert not in_polygon(pts[outside_start], poly).any(), (hazard["id"], route)
    assert len(route.legs) >= 1
    assert route.legs[0].start == (0.0, 0.0)
    for a, b in itertools.pairwise(route.legs):
        assert a.end == b.start


@pytest.mark.parametrize("scene", SCENES)
def test_every_item_of_every_scene_gets_a_clear_safe_route(scene):
    cfg = load_config().routes
    m = model(scene)
    items = [it for kind in KINDS for it in m[kind]]
    assert items
    for item in items:
        route = planner(scene).plan_to_item(item)
        if route is None:
            # no way a body fits through: there is one only at half the body's clearance
            tight = dataclasses.replace(cfg, clearance_m=cfg.clearance_m / 2)
            assert Planner.from_model(m, tight).plan_to_item(item) is not None, item["id"]
            continue
        check_route(route, m, cfg)
        end_to_target = math.dist(route.end, route.target)
        assert end_to_target <= route.arrive_m * 3 + 1e-6
        assert describe_route(route, Phraser("en"))


def test_routes_with_full_clearance_avoid_unknown_where_a_way_exists():
    route = planner("seminar_room").plan_to_item(model("seminar_room")["doors"][1])
    assert route is not None
    assert not (route.through_unknown or route.through_hazard or route.narrow)
    assert 3.0 < route.length_m < 5.0
    assert math.dist(route.end, route.target) <= route.arrive_m


# -- the simulated walk -----------------------------------------------------------------

HEIGHTS = (0.1, 0.5, 1.0, 1.6)
BODY_R = 0.25


class TrueWorld:
    """The scene's true geometry, seen from the original scan's user frame."""

    def __init__(self, scene: str) -> None:
        from app.sim.scene import ScannerPose
        from app.sim.simulator import Simulator

        self.sim = Simulator.from_scene_file(str(ROOT / "scenes" / f"{scene}.yaml"),
                                             load_config())
        pose = self.sim.scene.scanner
        self.origin = np.asarray(pose.position, dtype=float)
        self.yaw = pose.yaw
        c, s = math.cos(math.radians(pose.yaw)), math.sin(math.radians(pose.yaw))
        self.rot = np.array([[c, -s], [s, c]])                  # user xy -> world xy
        self.world = self.sim.with_pose(ScannerPose(position=(0.0, 0.0), height=0.0, yaw=0.0))

    def to_world(self, p: tuple[float, float]) -> np.ndarray:
        return self.origin + self.rot @ np.asarray(p, dtype=float)

    def bump(self, p: tuple[float, float], heading_deg: float, distance: float) -> str | None:
        """What the body hits walking ``distance`` from ``p`` (user frame), or None."""
        w = self.to_world(p)
        h = math.radians(heading_deg + self.yaw)
        d = np.array([math.cos(h), math.sin(h), 0.0])
        side = np.array([-d[1], d[0], 0.0])
        origins = np.array([[w[0], w[1], z] + k * side for z in HEIGHTS
                            for k in (-BODY_R, 0.0, BODY_R)])
        ranges, part = self.world.cast(origins, np.repeat(d[None], len(origins), axis=0))
        for r, i in zip(ranges.tolist(), part.tolist(), strict=True):
            if math.isfinite(r) and i < len(self.sim.parts):
                label = self.sim.parts[i].label
                if label not in ("floor", "ceiling") and r <= distance + BODY_R:
                    return label
        return None

    def falls(self, p: tuple[float, float]) -> bool:
        x, y = self.to_world(p)
        for f in self.sim.scene.floor:
            if f.region is not None and f.type in ("stairs_down", "drop_off"):
                x0, y0, x1, y1 = f.region
                if min(x0, x1) <= x <= max(x0, x1) and min(y0, y1) <= y <= max(y0, y1):
                    return True
        return False


@functools.cache
def world(scene: str) -> TrueWorld:
    return TrueWorld(scene)


def walk(scene: str, route: Route, phraser: Phraser, step_m: float = 0.5) -> Pose:
    """Follow the guidance: take the instruction, turn, walk up to a step, again."""
    w = world(scene)
    pose = Pose()
    leg = 0
    for _ in range(200):
        instr = next_instruction(route, pose, phraser, from_leg=leg)
        assert instr.text
        if instr.arrived:
            return pose
        leg = instr.leg
        heading = pose.heading_deg + instr.turn_deg
        step = min(step_m, instr.distance_m)
        hit = w.bump((pose.x, pose.y), heading, step)
        assert hit is None, f"{scene}: bumped into {hit} at {pose} ({instr.text})"
        h = math.radians(heading)
        pose = Pose(pose.x + step * math.cos(h), pose.y + step * math.sin(h), heading)
        assert not w.falls((pose.x, pose.y)), f"{scene}: fell at {pose}"
    raise AssertionError(f"{scene}: never arrived ({pose})")


WALKS = [("seminar_room", "doors", 1), ("seminar_room", "objects", 6), ("two_rooms", "doors", 1),
         ("living_room", "objects", 4), ("office", "objects", 10), ("corridor_doors", "doors", 1),
         ("stairwell_down", "walls", 3), ("outdoor_kerb", "hazards", 1)]


@pytest.mark.parametrize(("scene", "kind", "index"), WALKS)
def test_a_walk_following_the_guidance_arrives_without_collision(scene, kind, index):
    items = model(scene)[kind]
    item = items[min(index, len(items) - 1)]
    route = planner(scene).plan_to_item(item)
    assert route is not None
    end = walk(scene, route, Phraser("en"))
    assert math.hypot(end.x - route.target[0], end.y - route.target[1]) <= \
        max(route.arrive_m, math.dist(route.end, route.target)) + 0.35
    assert world(scene).bump((end.x, end.y), end.heading_deg, 0.0) is None


# -- synthetic maps -------------------------------------------------------------------------


def synthetic(rows: list[str], origin=(-1.0, -1.0), res: float = 0.1) -> dict:
    """A model whose map has row 0 at the lowest y (rows given top-down for readability)."""
    return {"grid": {"resolution": res, "origin": list(origin), "rows": rows[::-1]},
            "hazards": []}


def cfg(**kw) -> RoutesConfig:
    return dataclasses.replace(load_config().routes, **kw)


def room(width: int, height: int, fill: str = ".") -> list[list[str]]:
    return [list(fill * width) for _ in range(height)]


def test_a_wall_with_a_gap_is_passed_through_the_gap():
    grid = room(60, 40)
    for r in range(40):
        grid[r][30] = "#"
    for r in range(5, 14):                   # a 0.9 m gap near the top
        grid[r][30] = "."
    m = synthetic(["".join(r) for r in grid], origin=(-1.0, -2.0))
    route = Planner.from_model(m, cfg()).plan((4.2, 0.0))
    assert route is not None and not route.through_unknown and not route.narrow
    pts = samples(route)
    crossing = pts[np.argmin(np.abs(pts[:, 0] - 2.05))]
    assert 0.5 <= crossing[1] <= 1.4          # through the gap (rows 26..34 from the bottom)
    check_route(route, m, cfg())


def test_unknown_is_crossed_only_when_no_other_way_and_then_said():
    grid = room(60, 40)
    for r in range(40):
        grid[r][28:34] = "?" * 6            # wider than a sampling gap
    grid_open = [row[:] for row in grid]
    for r in range(30, 38):
        grid_open[r][28:34] = "." * 6
    closed = Planner.from_model(synthetic(["".join(r) for r in grid], (-1.0, -2.0)), cfg())
    route = closed.plan((4.2, 0.0))
    assert route is not None and route.through_unknown
    lines = describe_route(route, Phraser("en"))
    assert "Careful: the route crosses unmapped floor" in lines
    detour = Planner.from_model(synthetic(["".join(r) for r in grid_open], (-1.0, -2.0)), cfg())
    route = detour.plan((4.2, 0.0))
    assert route is not None and not route.through_unknown
    assert route.length_m > 3.8               # took the detour (straight: 3.5 metres)


def test_hazards_are_crossed_only_when_no_other_way():
    grid = room(60, 40)
    for r in range(40):
        grid[r][30] = "!"
    route = Planner.from_model(synthetic(["".join(r) for r in grid], (-1.0, -2.0)),
                               cfg()).plan((4.2, 0.0))
    assert route is not None and route.through_hazard
    assert "Careful: the route crosses a hazard" in describe_route(route, Phraser("en"))
    for r in range(2, 10):
        grid[r][30] = "."
    route = Planner.from_model(synthetic(["".join(r) for r in grid], (-1.0, -2.0)),
                               cfg()).plan((4.2, 0.0))
    assert route is not None and not route.through_hazard


def test_the_blind_cone_under_the_user_is_passable_and_the_goal_is_arrived_near():
    grid = room(50, 50)
    for r in range(50):
        for c in range(50):
            x, y = -2.5 + (c + 0.5) * 0.1, -2.5 + (r + 0.5) * 0.1
            if math.hypot(x, y) < 0.75:
                grid[r][c] = "?"
            if 1.8 <= x <= 2.2 and -0.2 <= y <= 0.2:
                grid[r][c] = "#"             # a box: cannot be stood on
    m = synthetic(["".join(r) for r in grid[::-1]], origin=(-2.5, -2.5))
    route = Planner.from_model(m, cfg()).plan((2.0, 0.0))
    assert route is not None and not route.through_unknown
    assert math.dist(route.end, (2.0, 0.0)) <= cfg().arrive_m
    assert route.end[0] < 1.8


def test_only_unknown_cells_behind_an_obstacle_seen_from_the_scanner_are_its_depth():
    from app.routes.floormap import behind

    fm = FloorMap.from_model(synthetic(["?" * 40] * 20, origin=(-1.0, -1.0)))
    assert fm is not None
    gx, gy = fm.centres()
    mask = np.zeros(fm.shape, dtype=bool)
    row, col = fm.cell_of((2.05, 0.05))
    mask[row, col] = True
    shadow = behind(mask, gx, gy, fm.resolution, 0.2)

    def at(x: float, y: float) -> bool:
        r, c = fm.cell_of((x, y))
        return bool(shadow[r, c])

    assert at(2.15, 0.05) and at(2.25, 0.05) and at(2.15, 0.15)     # behind it
    assert not at(1.95, 0.05) and not at(1.85, 0.05)                  # in front of it
    assert not at(2.05, 0.15) and not at(2.05, -0.05)                 # beside it
    assert not at(2.05, 0.05) and not at(2.45, 0.05)                  # itself; too far


def test_holes_along_a_walls_face_do_not_narrow_a_corridor():
    # a corridor 1 m wide between two walls seen edge-on: the scan leaves unknown holes on
    # the walls' faces, which are no part of the walls (taken as their depth, they would
    # leave no way with the body's clearance)
    grid = room(80, 12)
    for c in range(80):
        grid[0][c] = grid[11][c] = "#"
        if c % 3 == 0:
            grid[1][c] = grid[2][c] = grid[9][c] = grid[10][c] = "?"
    m = synthetic(["".join(r) for r in grid], origin=(-1.0, -0.6))
    planner = Planner.from_model(m, cfg())
    assert planner is not None
    route = planner.plan((6.0, 0.0))
    assert route is not None and not route.narrow
    check_route(route, m, cfg())


def test_no_map_or_no_way_gives_no_route():
    from app.routes import plan_route

    assert plan_route({"grid": None}, (1.0, 0.0), cfg()) is None
    grid = room(40, 40)
    for r in range(40):
        grid[r][25] = "#"
    m = synthetic(["".join(r) for r in grid], (-1.5, -2.0))
    assert plan_route(m, (3.0, 0.0), cfg()) is None
    assert describe_route(None, Phraser("en")) == ["No route found"]


def test_routes_import_no_speech_ui_or_hardware():
    code = ("import sys, app.routes; bad = [m for m in sys.modules if m.startswith(("
            "'app.speech', 'app.console', 'app.hardware', 'app.haptics', 'prompt_toolkit', "
            "'evdev', 'subprocess'))]; print(bad); sys.exit(1 if bad else 0)")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stdout + result.stderr
