"""Guidance to the doors of the bundled scenes, followed as a user would: arrives, no collision.

Run as a script for every door of every bundled scene (and of generated scenes in a folder):
``.venv/bin/python tests/console/test_console_doors.py [SCENE_OR_FOLDER ...]``.

Each door the first scan finds is matched to the scene's true doors (a door found where the
scene has none is counted apart), and whether the scene has a free way to it at all is decided
on the scene's true map (every cell probed with the walker's rays, drops as obstacles), so that
a door guidance cannot reach is told apart from one it fails to reach.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from app.config import ROOT, load_config
from app.console.session import build_session
from app.console.walk import FALL_DROP_M, FALL_REGIONS, GROUND_LABELS, HEAD_M, LOW_HIT_M, Walker
from app.routes import FloorMap, Planner
from app.sim.simulator import pose_matrix
from app.sim.truth import ground_truth

MAX_MOVES = 60
SAME_DOOR_M = 0.75
"""A found door this near a true door's centre is that door."""


@dataclass
class Trip:
    """One guided walk to one door.

    Attributes:
        true_door: the door found is one of the scene's doors.
        reachable: the scene's true map has a free way to it (None: not a true door).
        stuck: every step forward was refused where the user stood (never moved).
    """

    scene: str
    door: str
    planned: bool
    arrived: bool
    collisions: int
    refused: int
    moves: int
    replans: int
    true_door: bool = True
    reachable: bool | None = True
    stuck: bool = False
    end: tuple[float, float] = (0.0, 0.0)
    end_m: float | None = None
    """At the end, metres from the true door's centre (None: not a true door)."""
    cane: int = 0
    """Cane checks of the floor in the scanner's blind cone."""


def _config():
    return load_config(overrides={"speech": {"backend": "none"}})


def true_map(walker: Walker, like: FloorMap) -> FloorMap:
    """The scene's whole floor map in the start's user frame, on the cells of ``like``.

    A cell is an obstacle where the walker's rays meet something from ankle to head height
    (short horizontal rays four ways at every collision height, and a vertical ray down from
    head height), or where the floor drops (a fall region, or a cell more than a fall's drop
    below a neighbour); every other cell is floor.
    """
    from app.console.walk import RAY_HEIGHTS_M

    gx, gy = like.centres()
    world = np.array([walker.to_world(p) for p in np.stack([gx.ravel(), gy.ravel()], 1)])
    floor0 = walker.floor_height(walker.position)
    rot, trans = pose_matrix(walker.pose)
    sim, n = walker.sim, len(world)
    solid = np.zeros(n, dtype=bool)
    reach = like.resolution * 0.75
    for z in RAY_HEIGHTS_M:
        origins = np.column_stack([world, np.full(n, floor0 + z)])
        for d in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)):
            ranges, part = sim.cast((origins - trans) @ rot,
                                    np.tile(np.array(d, float) @ rot, (n, 1)))
            labels = np.array([sim.parts[i].label if i < len(sim.parts) else "floor"
                               for i in part.tolist()])
            solid |= (ranges < reach) & ~np.isin(labels, ("floor", "ceiling"))
    origins = np.column_stack([world, np.full(n, floor0 + HEAD_M)])
    ranges, part = sim.cast((origins - trans) @ rot, np.tile(np.array([0, 0, -1.0]) @ rot,
                                                                 (n, 1)))
    labels = np.array([sim.parts[i].label if i < len(sim.parts) else "floor"
                       for i in part.tolist()])
    solid |= np.isfinite(ranges) & (HEAD_M - ranges >= LOW_HIT_M) & ~np.isin(labels,
                                                                            GROUND_LABELS)
    # a drop's edge: a cell more than a fall's drop below a neighbour (a sunken floor is
    # entered by its ramp, not over its edge)
    height = np.array([walker.floor_height(tuple(p)) for p in world]).reshape(like.shape)
    pad = np.pad(height, 1, mode="edge")
    rows, cols = like.shape
    higher = np.max([pad[1 + dr:1 + dr + rows, 1 + dc:1 + dc + cols]
                     for dr in (-1, 0, 1) for dc in (-1, 0, 1)], axis=0)
    drop = (higher - height > FALL_DROP_M).ravel()
    for f in walker.sim.scene.floor:
        if f.type in FALL_REGIONS and f.region is not None:
            x0, y0, x1, y1 = f.region
            drop |= ((world[:, 0] >= min(x0, x1)) & (world[:, 0] <= max(x0, x1))
                     & (world[:, 1] >= min(y0, y1)) & (world[:, 1] <= max(y0, y1)))
    cells = np.where(solid | drop, ord("#"), ord(".")).astype(np.uint8).reshape(like.shape)
    return FloorMap(cells, like.resolution, like.origin)


def guide_to_doors(scene: Path, config=None) -> list[Trip]:
    """Guide to every door the first scan finds, one fresh session each."""
    config = config or _config()
    probe = build_session(config, str(scene), printer=lambda _l: None)
    probe.scan()
    model = probe.model or {}
    doors = list(model.get("doors") or ())
    walker = probe.surveyor.walker
    truth = ground_truth(walker.sim, config.analysis)["doors"]
    like = FloorMap.from_model(model)
    planner = Planner(true_map(walker, like), config.routes) if like is not None else None
    probe.close("probe", wait_s=0)
    trips = []
    for door in doors:
        near = [t for t in truth if math.dist(t["center"], door["center"]) <= SAME_DOOR_M]
        trip = _trip(scene, config, door["id"])
        trip.true_door = bool(near)
        trip.reachable = (None if not near else planner is not None and planner.plan(
            tuple(near[0]["center"])) is not None)
        if near:
            trip.end_m = round(math.dist(trip.end, walker.to_world(near[0]["center"])), 2)
        trips.append(trip)
    return trips


def _trip(scene: Path, config, door: str) -> Trip:
    events: list[tuple[str, dict]] = []
    s = build_session(config, str(scene), printer=lambda _l: None,
                      on_event=lambda t, **f: events.append((t, f)))
    s.scan()
    for _ in range(len(s.model.get("doors") or ()) + 1):
        if s.current is not None and s.current.get("id") == door:
            break
        s.handle_key("d")
    s.handle_key("g")
    planned = s.guide.current is not None
    moves = 0
    while s.guide.current is not None and moves < MAX_MOVES:
        ins = s.guide.current.last
        if abs(ins.turn_deg) >= 15:
            s.walk(turn=round(ins.turn_deg / 15) * 15)
        else:
            s.walk(forward=min(config.console.step_m, max(ins.distance_m, 0.1)))
        moves += 1
    arrived = any(f.get("arrived") for t, f in events if t == "guidance")
    replans = sum(1 for t, f in events if t == "guidance" and f.get("replanned"))
    refused = sum(1 for t, _ in events if t == "refused")
    walked = any(t == "walk" and f.get("distance") for t, f in events)
    trip = Trip(scene.stem, door, planned, arrived,
                sum(1 for t, _ in events if t == "collision"), refused, moves, replans,
                stuck=refused > 0 and not walked, end=s.surveyor.walker.position,
                cane=sum(1 for t, _ in events if t == "cane"))
    s.close("done", wait_s=0)
    return trip


@pytest.mark.parametrize("scene", ["seminar_room", "corridor_doors"])
def test_guidance_reaches_the_doors_without_a_collision(scene: str):
    trips = guide_to_doors(ROOT / "scenes" / f"{scene}.yaml")
    assert trips, "no door found"
    for t in trips:
        assert t.collisions == 0, t
    assert any(t.arrived for t in trips), trips


def summary(trips: list[Trip]) -> str:
    """The figures over all trips, true doors apart from doors found where none is."""
    true = [t for t in trips if t.true_door]
    reach = [t for t in true if t.reachable]
    fails = [t for t in reach if not t.arrived]
    ends = sorted(t.end_m for t in reach if t.arrived and t.end_m is not None)
    n = len(trips)
    return "\n".join([
        f"doors found {n}: {len(true)} true, {n - len(true)} where the scene has none "
        f"(planned {sum(t.planned for t in trips) - sum(t.planned for t in true)}, "
        f"arrived {sum(t.arrived for t in trips) - sum(t.arrived for t in true)})",
        f"true doors {len(true)}: reachable in the scene {len(reach)}, "
        f"unreachable {len(true) - len(reach)} (said 'No route found' "
        f"{sum(not t.planned or not t.arrived for t in true if not t.reachable)})",
        f"reachable {len(reach)}: planned {sum(t.planned for t in reach)}, "
        f"arrived {sum(t.arrived for t in reach)}, not arrived {len(fails)} "
        f"(stuck at the start, every step refused: {sum(t.stuck for t in fails)}); "
        f"arrived at the door's centre within "
        f"{ends[len(ends) // 2] if ends else 0} m (median), {ends[-1] if ends else 0} m (most)",
        f"all walks: collisions {sum(t.collisions for t in trips)}, "
        f"refused steps {sum(t.refused for t in trips)}, "
        f"cane checks {sum(t.cane for t in trips)}, "
        f"moves {sum(t.moves for t in trips)} "
        f"(mean {sum(t.moves for t in trips) / max(n, 1):.1f}), "
        f"replans {sum(t.replans for t in trips)}",
    ])


if __name__ == "__main__":
    paths: list[Path] = []
    for arg in sys.argv[1:] or [str(ROOT / "scenes")]:
        p = Path(arg)
        paths += sorted(p.glob("*.yaml")) if p.is_dir() else [p]
    all_trips = []
    once = _config()  # loaded once: every scene is walked with the same settings
    for path in paths:
        for t in guide_to_doors(path, once):
            all_trips.append(t)
            print(f"{t.scene:20} {t.door:8} true={t.true_door} reachable={t.reachable} "
                  f"planned={t.planned} arrived={t.arrived} collisions={t.collisions} "
                  f"refused={t.refused} cane={t.cane} stuck={t.stuck} moves={t.moves} "
                  f"replans={t.replans} "
                  f"end_m={t.end_m}",
                  flush=True)
    print(summary(all_trips))
