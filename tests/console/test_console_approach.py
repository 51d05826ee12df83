"""Walking straight at every bundled hazard from 3 metres: warned at every step within 2 metres,
the last warning urgent, "Stop" before any fall, no bump without a warning first, and said
again when the user turns away and back to face it.

Run as a script for the figures of every walk: ``.venv/bin/python
tests/console/test_console_approach.py``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from app.analysis.geometry2d import points_in_polygon
from app.config import ROOT, load_config
from app.console.session import build_session
from app.sim.truth import ground_truth
from app.vocabulary import DROPS, FAMILY

SCENES = sorted((ROOT / "scenes").glob("*.yaml"))
START_M = 3.0
STEP_M = 0.5
WITHIN_M = 2.0
MAX_STEPS = 10
TURN_TEST_M = 1.5
"""Within this distance the walk turns away and back once: the hazard must be said again."""


def _config():
    return load_config(overrides={"speech": {"backend": "none"}})  # the default sweep


@dataclass
class Walk:
    """One walk at one hazard and what was said on the way."""

    scene: str
    hazard: str
    family: str
    drop: bool
    steps: list[dict[str, Any]] = field(default_factory=list)
    end: str = "walked"
    start: tuple[float, float] = (0.0, 0.0)
    resaid_on_turn: bool | None = None
    """Turned away (90 degrees) and back to face it within 1 and a half metres: said again?
    (None: the walk never came that near.)"""

    @property
    def within(self) -> list[dict[str, Any]]:
        return [s for s in self.steps if 0.0 < s["true_m"] <= WITHIN_M + 0.05]

    @property
    def missed(self) -> int:
        """Steps within 2 metres with no warning of the hazard."""
        return sum(1 for s in self.within if not s["warned"])

    @property
    def last_urgent(self) -> bool:
        warned = [s for s in self.within if s["warned"]]
        return bool(warned) and warned[-1]["urgent"]

    @property
    def fell_unstopped(self) -> bool:
        return self.end == "fall" and not self.steps[-1]["stop"]

    @property
    def silent_bump(self) -> bool:
        return self.end == "bump" and not (self.steps[-1]["warned"]
                                           or self.steps[-1]["obstacle"])

    @property
    def early_urgent(self) -> int:
        """Urgent warnings of it farther than 2 metres: too soon to be urgent."""
        return sum(1 for s in self.steps if s["urgent"] and s["true_m"] > WITHIN_M + 0.25)


def _world_region(h: dict[str, Any], pose) -> np.ndarray:
    c, s = math.cos(math.radians(pose.yaw)), math.sin(math.radians(pose.yaw))
    rot = np.array([[c, s], [-s, c]])
    return np.asarray(h["region"], dtype=np.float64) @ rot + np.asarray(pose.position)


def _along(region: np.ndarray, start: np.ndarray, u: np.ndarray) -> float:
    """Metres from ``start`` along ``u`` to the region (inf when the line misses it)."""
    t = np.arange(0.0, 6.0, 0.01)
    pts = start + t[:, None] * u
    inside = points_in_polygon(pts, region)
    return float(t[np.argmax(inside)]) if inside.any() else math.inf


def _starts(region: np.ndarray, scanner: np.ndarray):
    """Start places 3 metres before the region, facing it, nearest the scene's scanner first."""
    centre = region.mean(axis=0)
    base = math.atan2(*(centre - scanner)[::-1])
    for turn in (0, 20, -20, 40, -40, 60, -60, 90, -90, 180):
        h = base + math.radians(turn)
        u = np.array([math.cos(h), math.sin(h)])
        # the region's edge on the line through its centre, then 3 metres back
        back = centre - 6.0 * u
        d = _along(region, back, u)
        if not math.isfinite(d):
            continue
        yield back + (d - START_M) * u, u


def walk_at(scene: Path, config=None) -> list[Walk]:
    """Every walk of one scene: one per hazard of its ground truth."""
    config = config or _config()
    session = build_session(config, str(scene), printer=lambda _l: None)
    walker = session.surveyor.walker
    base = walker.sim
    truth = ground_truth(base, config.analysis)
    session.close("probe", wait_s=0)
    walks = []
    for h in truth["hazards"]:
        region = _world_region(h, base.pose)
        if len(region) < 3:
            continue
        walks.append(_one_walk(scene, config, h, region, np.asarray(base.pose.position)))
    return walks


def _one_walk(scene: Path, config, h: dict[str, Any], region: np.ndarray,
              scanner: np.ndarray) -> Walk:
    events: list[tuple[str, dict[str, Any]]] = []
    session = build_session(config, str(scene), printer=lambda _l: None,
                            on_event=lambda t, **f: events.append((t, f)))
    walker = session.surveyor.walker
    family = FAMILY.get(h["type"], h["type"])
    walk = Walk(scene.stem, f"{h['type']} ({h['feature']})", family, h["type"] in DROPS)
    for start, u in _starts(region, scanner):
        heading = math.degrees(math.atan2(u[1], u[0]))
        walker.place((float(start[0]), float(start[1])), heading)
        inside_room = walker.floor_height(walker.position) > -0.05
        if inside_room and walker.obstacle(0.05) is None and walker.overhead(0.05) is None:
            break
    else:
        walk.end = "no start"
        session.close("no start", wait_s=0)
        return walk
    walk.start = walker.position
    session.scan(after_walk=True)       # the first look, 3 metres away
    session.tracker.seen([], session.to_world)
    mark = 0
    pending = _said(events, mark, family)
    mark = len(events)
    for _ in range(MAX_STEPS):
        true_m = _along(region, np.asarray(walker.position), u)
        walk.steps.append({"true_m": round(true_m, 2), **pending})
        if true_m <= 0.0:
            break
        if walk.resaid_on_turn is None and STEP_M < true_m <= TURN_TEST_M:
            session.walk(turn=90)
            mark = len(events)
            session.walk(turn=-90)
            walk.resaid_on_turn = _said(events, mark, family)["warned"]
            mark = len(events)
        results = session.walk(forward=STEP_M)
        pending = _said(events, mark, family)
        mark = len(events)
        if not results or results[-1].kind != "moved":
            last = results[-1].kind if results else "refused"
            if any(t == "refused" for t, _ in events[-10:]):
                last = "refused"
            walk.end = last
            break
    session.close("done", wait_s=0)
    return walk


def _said(events, mark: int, family: str) -> dict[str, Any]:
    warned = urgent = stop = obstacle = False
    for t, f in events[mark:]:
        if t != "warning":
            continue
        if f.get("type") == "obstacle":
            obstacle = True
            continue
        if FAMILY.get(str(f.get("type")), f.get("type")) != family:
            continue
        warned = True
        text = str(f.get("text", ""))
        urgent = urgent or f.get("priority") == "urgent"
        stop = stop or text.startswith("Stop")
    return {"warned": warned, "urgent": urgent, "stop": stop, "obstacle": obstacle}


def report(walks: list[Walk]) -> dict[str, int]:
    """The figures over all walks."""
    return {
        "walks": len(walks),
        "no_start": sum(1 for w in walks if w.end == "no start"),
        "steps_within_2m": sum(len(w.within) for w in walks),
        "missed_steps": sum(w.missed for w in walks),
        "last_not_urgent": sum(1 for w in walks if w.within and not w.last_urgent),
        "falls": sum(1 for w in walks if w.end == "fall"),
        "falls_without_stop": sum(1 for w in walks if w.fell_unstopped),
        "bumps": sum(1 for w in walks if w.end == "bump"),
        "silent_bumps": sum(1 for w in walks if w.silent_bump),
        "early_urgent": sum(w.early_urgent for w in walks),
        "turned_back": sum(1 for w in walks if w.resaid_on_turn is not None),
        "turned_back_not_resaid": sum(1 for w in walks if w.resaid_on_turn is False),
    }


@pytest.mark.parametrize("scene", [s for s in SCENES if s.stem in (
    "stairwell_down", "outdoor_kerb", "stairs_up")], ids=lambda p: p.stem)
def test_walking_straight_at_a_hazard_is_warned_all_the_way(scene: Path):
    walks = [w for w in walk_at(scene) if w.end != "no start"]
    assert walks, "no hazard could be walked at"
    figures = report(walks)
    detail = "\n".join(f"{w.hazard}: {w.end} {w.steps}" for w in walks)
    assert figures["missed_steps"] == 0, detail
    assert figures["last_not_urgent"] == 0, detail
    assert figures["falls_without_stop"] == 0, detail
    assert figures["silent_bumps"] == 0, detail
    assert figures["turned_back_not_resaid"] == 0, detail


def test_a_hazard_the_scan_no_longer_shows_is_said_again_on_turning_back_to_face_it():
    from app.console.approach import ApproachTracker

    tracker = ApproachTracker(step_m=0.5, body_radius_m=0.25)
    cable = {"id": "hazard-1", "type": "cable", "severity": "warning", "position": [1.5, 0.0],
             "distance": 1.5, "bearing_deg": 0.0,
             "region": [[1.5, -1.0], [1.55, -1.0], [1.55, 1.0], [1.5, 1.0]]}

    def same(p):
        return (float(p[0]), float(p[1]))

    def left(p):        # the user frame turned 90 degrees to the left: scene to user
        return (float(p[1]), -float(p[0]))

    assert len(tracker.step([cable], same, same)) == 1
    # turned away: the scan shows it no more, it is off the way
    assert tracker.step([], lambda p: (-float(p[1]), float(p[0])), left) == []
    # turned back: still not shown by the scan (a thin cable), said again from memory
    again = tracker.step([], same, same)
    assert len(again) == 1 and again[0].remembered
    assert again[0].item["distance"] == pytest.approx(1.5, abs=0.06)
    # standing still facing it: not said once more
    assert tracker.step([], same, same) == []


if __name__ == "__main__":
    everything = []
    for path in SCENES:
        found = walk_at(path)
        everything += found
        for w in found:
            marks = " ".join(f"{s['true_m']}:{'W' if s['warned'] else '-'}"
                             f"{'U' if s['urgent'] else ''}{'S' if s['stop'] else ''}"
                             f"{'O' if s['obstacle'] else ''}" for s in w.steps)
            turn = {None: "", True: " turned back: said again", False: " turned back: SILENT"}
            print(f"{w.scene:15} {w.hazard:32} {w.end:8} {marks}{turn[w.resaid_on_turn]}")
    print(report(everything))
    sys.exit(0)
