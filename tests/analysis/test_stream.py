"""A scan as a stream: the early warning while the sweep goes on, work per block, corrections."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from app.analysis.grid import GridSpec, project
from app.analysis.stream import (
    EARLY_BEHIND_M,
    EARLY_RADIUS_M,
    Correction,
    EarlyWarning,
    ScanStream,
    corrections,
    urgent_ahead,
)
from app.config import load_config
from app.scan.lines import assemble
from app.sim.simulator import Simulator
from app.understanding import DETECTORS
from tests.conftest import scene_path

BLOCK = 10          # 0.25 s of sweep at 40 lines a second


def _config(lead_in_deg: float):
    cfg = load_config()
    return dataclasses.replace(cfg, scanner=dataclasses.replace(cfg.scanner,
                                                                lead_in_deg=lead_in_deg))


@functools.cache
def _run(name: str, lead_in_deg: float = 30.0, nearer_m: float = 0.0):
    """Stream one scene's simulated sweep (the scanner ``nearer_m`` further along +x); the
    stream, what each block returned, the result."""
    cfg = _config(lead_in_deg)
    sim = Simulator.from_scene_file(scene_path(name), cfg)
    pose = sim.scene.scanner
    sim = sim.with_pose(dataclasses.replace(pose, position=(pose.position[0] + nearer_m,
                                                            pose.position[1])))
    stream = ScanStream(cfg.scanner, cfg.analysis, detectors=DETECTORS)
    fed = []
    for block in sim.lines(seed=cfg.analysis.seed, block=BLOCK):
        warned = stream.feed(block)
        fed.append((len(assemble(block, cfg.scanner)), stream.work.last_projected,
                    stream.work.analyses, warned))
    return stream, fed, stream.finish()


def test_a_drop_ahead_is_warned_before_the_sweep_ends():
    # half a metre nearer than the scene's scanner, which sees the edge at 2 metres, the line
    # of urgency
    stream, fed, result = _run("stairwell_down", nearer_m=0.5)
    assert result.early_line is not None and result.early_line < result.lines
    # a third of the sweep: 2 x 30 degrees of lead-in of 180
    assert result.early_line <= 0.4 * result.lines
    drops = [w for w in result.early if w.family == "down"]
    assert drops and all(w.line == result.early_line for w in drops)
    assert all(abs(w.item["bearing_deg"]) <= 30 and w.item["distance"] <= 2.0 for w in drops)
    # said with the block that completed the sector, and confirmed by the full analysis
    when = [k for k, (_, _, _, warned) in enumerate(fed) if warned]
    assert when == [result.early_line // BLOCK - 1]
    assert not [c for c in result.corrections if c.warning.family == "down"]
    assert any(h["type"] in ("drop_off", "stairs_down", "step_down")
               and h["severity"] == "urgent" for h in result.analysis.model["hazards"])


def test_no_early_warning_in_a_room_without_one():
    _, fed, result = _run("office")
    assert result.early_line is not None          # the sector was covered and analysed early
    assert result.early == [] and result.corrections == []
    assert not any(warned for *_, warned in fed)


def test_without_a_lead_in_the_sector_ahead_is_complete_only_at_the_end():
    cfg = _config(0.0)
    sim = Simulator.from_scene_file(scene_path("stairwell_down"), cfg)
    stream = ScanStream(cfg.scanner, cfg.analysis)          # the engine alone: no detectors
    blocks = list(sim.lines(seed=cfg.analysis.seed, block=BLOCK))
    for block in blocks[:-1]:
        stream.feed(block)
        assert not stream.sector_covered and stream.work.analyses == 0
    stream.feed(blocks[-1])
    assert stream.sector_covered and stream.early_line == stream.work.lines


def test_after_the_early_analysis_each_block_costs_its_own_points_only():
    stream, fed, result = _run("office")
    first = result.early_line // BLOCK                   # blocks fed up to the early analysis
    later = fed[first:]
    assert later and all(projected == n for n, projected, _, _ in later)
    assert all(analyses == 1 for _, _, analyses, _ in later)    # no rerun on the whole cloud
    assert stream.work.projected == sum(n for n, *_ in later)
    assert stream.work.analyses == 2                            # the early and the full one
    # the running map counted block by block is the map of all the points at once
    frame = stream.early_analysis.frame
    whole = project(frame.to_user(stream.points), load_config().analysis)
    for layer in ("floor", "obstacle", "below", "low"):
        assert np.array_equal(getattr(stream.grid, layer), getattr(whole, layer)), layer
    assert np.array_equal(stream.grid.cells, whole.cells)


def _drop(distance: float, bearing: float = 0.0, severity: str = "urgent") -> dict:
    return {"type": "drop_off", "distance": distance, "bearing_deg": bearing,
            "severity": severity, "id": "hazard-1"}


def test_a_correction_when_the_full_model_drops_an_early_warning():
    early = [EarlyWarning("hazard", _drop(1.5), line=100, points=100000)]
    assert corrections(early, {"hazards": [_drop(1.55, 2.0)], "objects": []}) == []
    gone = corrections(early, {"hazards": [], "objects": []})
    assert gone == [Correction(early[0], "gone")]
    later = _drop(1.6, 1.0, severity="warning")
    assert corrections(early, {"hazards": [later], "objects": []}) == [
        Correction(early[0], "not_urgent", later)]
    # another drop elsewhere does not confirm this one
    assert corrections(early, {"hazards": [_drop(1.5, 90.0)], "objects": []})[0].change \
        == "gone"


@pytest.mark.parametrize(("item", "urgent"), [
    ({"class": "chair", "distance": 1.4, "bearing_deg": -12.0}, True),
    ({"class": "chair", "distance": 1.4, "bearing_deg": -40.0}, False),     # beside the way
    ({"class": "chair", "distance": 2.6, "bearing_deg": 0.0}, False),       # further than 2 m
    ({"class": "chair", "distance": 1.0, "bearing_deg": 180.0}, False),     # behind
])
def test_an_obstacle_is_urgent_only_on_the_way_within_two_metres(item, urgent):
    assert bool(urgent_ahead({"hazards": [], "objects": [item]})) is urgent
    warning_only = _drop(1.5, severity="warning")
    assert urgent_ahead({"hazards": [warning_only], "objects": []}) == []


@pytest.mark.parametrize(("block", "early_line"), [(1, 99), (10, 100), (37, 111)])
def test_the_sector_is_complete_at_the_same_line_whatever_the_blocks(block, early_line):
    cfg = _config(30.0)
    sim = Simulator.from_scene_file(scene_path("office"), cfg)
    stream = ScanStream(cfg.scanner, cfg.analysis)
    for b in sim.lines(seed=cfg.analysis.seed, block=block):
        stream.feed(b)
    # 2 x 30 degrees at 0.6 degrees a line, to the whole degree: the 99th line reaches the
    # last degree of the sector; a block ends at or after it
    assert stream.early_line == early_line and stream.work.analyses == 1


def test_the_early_analysis_looks_ahead_within_its_radius_the_map_at_everything():
    stream, fed, result = _run("stairwell_down", nearer_m=0.5)
    early = stream.early_analysis
    swept = sum(n for n, *_ in fed[:result.early_line // BLOCK])      # points swept by then
    looked = early.model["source"]["points"]
    assert 0 < looked < swept / 1.5 and result.early[0].points == looked
    x, y = early.points[:, 0], early.points[:, 1]           # the scene's scanner stands level
    assert (x > -EARLY_BEHIND_M - 0.05).all() and (np.hypot(x, y) < EARLY_RADIUS_M + 0.05).all()
    cfg = load_config().analysis
    assert early.grid.spec.shape[0] < GridSpec.around_user(cfg).shape[0]
    assert stream.grid.spec == GridSpec.around_user(cfg)      # the running map: full size


def test_ahead_is_level_about_gravity_toward_forward():
    cfg = load_config()
    stream = ScanStream(cfg.scanner, cfg.analysis, gravity=np.array([0.0, -9.8, 0.0]),
                        forward=np.array([0.0, 0.3, 1.0]))         # up is +y, ahead is +z
    pts = np.array([[0.0, 5.0, 1.0],        # high above, a metre ahead: kept
                    [3.5, -1.0, 0.0],       # beside, 3.5 metres level: kept
                    [0.0, 0.0, -0.5],       # half a metre behind: kept
                    [0.0, 0.0, -2.0],       # two metres behind
                    [0.0, 1.0, 4.5]])       # beyond the radius ahead
    assert stream.ahead(pts).tolist() == [True, True, True, False, False]
