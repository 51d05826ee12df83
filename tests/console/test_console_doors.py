"""Guidance to the doors of the bundled scenes, followed as a user would: arrives, no collision.

Run as a script for every door of every bundled scene (and of generated scenes in a folder):
``.venv/bin/python tests/console/test_console_doors.py [SCENE_OR_FOLDER ...]``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from app.config import ROOT, load_config
from app.console.session import build_session

MAX_MOVES = 60


@dataclass
class Trip:
    """One guided walk to one door."""

    scene: str
    door: str
    planned: bool
    arrived: bool
    collisions: int
    refused: int
    moves: int
    replans: int


def _config():
    return load_config(overrides={"speech": {"backend": "none"}})


def guide_to_doors(scene: Path, config=None) -> list[Trip]:
    """Guide to every door the first scan finds, one fresh session each."""
    config = config or _config()
    probe = build_session(config, str(scene), printer=lambda _l: None)
    probe.scan()
    doors = [d["id"] for d in (probe.model or {}).get("doors") or ()]
    probe.close("probe", wait_s=0)
    return [_trip(scene, config, door) for door in doors]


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
    trip = Trip(scene.stem, door, planned, arrived,
                sum(1 for t, _ in events if t == "collision"),
                sum(1 for t, _ in events if t == "refused"), moves, replans)
    s.close("done", wait_s=0)
    return trip


@pytest.mark.parametrize("scene", ["seminar_room", "corridor_doors"])
def test_guidance_reaches_the_doors_without_a_collision(scene: str):
    trips = guide_to_doors(ROOT / "scenes" / f"{scene}.yaml")
    assert trips, "no door found"
    for t in trips:
        assert t.collisions == 0, t
    assert any(t.arrived for t in trips), trips


if __name__ == "__main__":
    paths: list[Path] = []
    for arg in sys.argv[1:] or [str(ROOT / "scenes")]:
        p = Path(arg)
        paths += sorted(p.glob("*.yaml")) if p.is_dir() else [p]
    all_trips = []
    for path in paths:
        for t in guide_to_doors(path):
            all_trips.append(t)
            print(f"{t.scene:20} {t.door:8} planned={t.planned} arrived={t.arrived} "
                  f"collisions={t.collisions} refused={t.refused} moves={t.moves} "
                  f"replans={t.replans}")
    n = len(all_trips)
    print(f"doors {n}, planned {sum(t.planned for t in all_trips)}, "
          f"arrived {sum(t.arrived for t in all_trips)}, "
          f"collisions {sum(t.collisions for t in all_trips)}, "
          f"refused steps {sum(t.refused for t in all_trips)}, "
          f"moves {sum(t.moves for t in all_trips)} "
          f"(mean {sum(t.moves for t in all_trips) / max(n, 1):.1f}), "
          f"replans {sum(t.replans for t in all_trips)}")
