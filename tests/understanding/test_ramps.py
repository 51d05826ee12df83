"""Ramps read from the height map: a slope found cell by cell, a small ramp with no plane of
its own in the cloud, a kerb's ramp that is no step, and flights that are no ramps."""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest

from app.config import load_config
from app.sim.scene import parse_scene
from app.sim.simulator import Simulator
from app.understanding import understand
from app.understanding.ramps import _local_planes

ROOM = {"scanner": {"position": [1.0, 3.0], "height": 0.75},
        "room": {"outline": [[0, 0], [7, 0], [7, 6], [0, 6]], "height": 2.6}}


@functools.cache
def _model(key: str) -> dict:
    doc = json.loads(key)
    cfg = load_config(user=False)
    sim = Simulator(parse_scene(doc, "purpose-built"), cfg.scanner)
    return understand(sim.scan(seed=0).points, cfg.analysis,
                      source={"kind": "scene", "name": "purpose-built"}).model


def model_of(doc: dict) -> dict:
    return _model(json.dumps(doc, sort_keys=True))


def _of(model: dict, *kinds: str) -> list[dict]:
    return [h for h in model["hazards"] if h["type"] in kinds]


def _grid(n: int = 20, res: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    xs = (np.arange(n) + 0.5) * res
    return np.meshgrid(xs, xs)


def test_a_cells_slope_is_the_plane_through_the_cells_around_it():
    """A surface rising 10 centimetres a metre along x: every cell with its window seen reads
    that slope and fits it to the millimetre; fewer cells seen, fewer counted."""
    gx, gy = _grid()
    z = 0.1 * gx + 0.02
    seen = np.ones(gx.shape, dtype=bool)
    seen[0, :] = False
    slope, rms, count = _local_planes(seen, gx, gy, np.where(seen, z, 0.0), 2)
    inner = (slice(3, -3), slice(3, -3))
    assert np.allclose(slope[0][inner], 0.1, atol=1e-9)
    assert np.allclose(slope[1][inner], 0.0, atol=1e-9)
    assert np.all(rms[inner] < 1e-6)
    # row 0 unseen, the grid's edge before it: 5 rows of 5, 3 of them, 2
    assert (count[10, 10], count[1, 10], count[0, 10]) == (25, 15, 10)


def test_a_step_fits_no_plane():
    """Two levels 10 centimetres apart: the cells whose window holds both fit no plane (their
    heights lie centimetres off any), those on one level fit a flat one."""
    gx, gy = _grid()
    z = np.where(gx < 1.0, 0.0, -0.1)
    slope, rms, _ = _local_planes(np.ones(gx.shape, dtype=bool), gx, gy, z, 2)
    assert np.all(rms[:, 9:11] > 0.02)                     # at the edge
    assert np.all(rms[:, 14:18] < 1e-6) and np.allclose(slope[:, :, 14:18], 0.0, atol=1e-9)


def test_a_small_ramp_in_a_sunken_floor_is_a_ramp_with_its_gradient():
    """A ramp 80 centimetres long and wide, 10 centimetres down into a sunken floor (7.1
    degrees, 12 percent): too few returns for a plane of its own among the cloud's, it is
    found from the height map, where it starts, with its slope; the sunken floor's edge
    stays a step down."""
    m = model_of({**ROOM, "floor": [
        {"type": "step", "region": [3.0, 1.5, 4.5, 4.5], "height": -0.1},
        {"type": "ramp", "region": [3.0, 2.6, 3.8, 3.4], "direction": 0, "drop": 0.1}]})
    ramps = _of(m, "ramp_down", "ramp_up")
    assert len(ramps) == 1, m["hazards"]
    r = ramps[0]
    assert r["type"] == "ramp_down"
    assert r["slope_deg"] == pytest.approx(math.degrees(math.atan(0.1 / 0.8)), abs=1.5)
    assert r["gradient_percent"] == pytest.approx(12, abs=3)
    assert r["distance"] == pytest.approx(2.0, abs=0.3) and abs(r["bearing_deg"]) < 15
    assert _of(m, "step_down"), m["hazards"]


def test_a_kerbs_ramp_is_a_ramp_and_no_step():
    """Outdoors a kerb drops 10 centimetres to the road 2.5 metres ahead, with a ramp 1.2
    metres long down to it on the left (4.8 degrees): a ramp there, said with its slope, and
    no step at its top; the kerb beside it stays a step down."""
    m = model_of({"scanner": {"position": [0.0, 0.0], "height": 0.75}, "ground": 30,
                  "floor": [{"type": "drop_off", "region": [2.5, -10, 14, 10], "depth": 0.1},
                            {"type": "ramp", "region": [2.5, 1.0, 3.7, 2.5], "direction": 0,
                             "drop": 0.1}]})
    ramps = _of(m, "ramp_down", "ramp_up")
    assert len(ramps) == 1, m["hazards"]
    x, y = ramps[0]["position"]
    assert 2.2 <= x <= 3.0 and 0.6 <= y <= 2.5, ramps
    assert ramps[0]["slope_deg"] == pytest.approx(4.8, abs=1.5)
    steps = _of(m, "step_down", "drop_off")
    assert any(abs(s["position"][1]) < 1.0 for s in steps), steps     # the kerb ahead
    assert not [s for s in steps if 1.2 < s["position"][1] < 2.3
                and s["position"][0] < 2.8], steps                    # none at the ramp's top


@pytest.mark.parametrize("flight", [
    {"type": "stairs_down", "region": [3.0, 2.0, 6.0, 4.0], "direction": 0, "steps": 5,
     "rise": 0.17, "run": 0.3},
    {"type": "stairs_up", "start": [3.0, 3.0], "width": 1.5, "direction": 0, "steps": 6,
     "rise": 0.17, "run": 0.28}])
def test_a_flight_is_no_ramp(flight):
    """Treads a rise apart fit no plane, up or down: a flight holds no ramp."""
    m = model_of({**ROOM, "floor": [flight]})
    assert not _of(m, "ramp_down", "ramp_up"), m["hazards"]
    assert m["hazards"], "the flight itself is found"


def test_a_level_floor_with_furniture_holds_no_ramp():
    """A box, a table and a bench on a level floor: flat tops and their edges, no slope."""
    m = model_of({**ROOM, "objects": [{"class": "box", "position": [3.0, 2.0]},
                                      {"class": "table", "position": [4.5, 4.0]},
                                      {"class": "bench", "position": [2.5, 4.5], "yaw": 30}]})
    assert not _of(m, "ramp_down", "ramp_up"), m["hazards"]


def test_cells_in_a_line_fit_no_plane():
    """A lidar's ring crossing a window is a line of cells: any tilt fits it, so no slope is
    read there (its fit is infinitely bad), while the same cells filling the window fit."""
    gx, gy = _grid()
    z = 0.3 * gx
    line = np.zeros(gx.shape, dtype=bool)
    line[10, :] = True
    _, rms, _ = _local_planes(line, gx, gy, np.where(line, z, 0.0), 2, 0.005)
    assert np.all(np.isinf(rms[10, 3:-3]))
    _, rms, _ = _local_planes(np.ones(gx.shape, dtype=bool), gx, gy, z, 2, 0.005)
    assert np.all(rms[3:-3, 3:-3] < 1e-6)
