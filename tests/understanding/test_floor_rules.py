"""The rules of floor hazards on small synthetic clouds: drops, unknown floor, steps, stairs."""

from __future__ import annotations

import numpy as np
import pytest

from app.understanding import understand
from app.understanding.hazards import severity

H = 0.75      # the scanner's height


def _room(floor_to_x: float = 1.6, keep=None, seed: int = 0) -> np.ndarray:
    """A dense floor 0.75 m below the scanner from x = -3 to ``floor_to_x`` and walls on three
    sides up to 2.5 m; nothing beyond the floor's end ahead (the beams fell past it).
    ``keep(xy) -> bool mask`` thins the floor's returns."""
    rng = np.random.default_rng(seed)
    g = np.arange(-3.0, 3.0, 0.02)
    x, y = np.meshgrid(np.arange(-3.0, floor_to_x, 0.02), g)
    floor = np.stack([x.ravel(), y.ravel(), np.full(x.size, -H)], axis=1)
    if keep is not None:
        floor = floor[keep(floor[:, :2])]
    z = np.arange(-H, 2.5 - H, 0.03)
    a, b = np.meshgrid(g, z)
    walls = [np.stack([np.full(a.size, -3.0), a.ravel(), b.ravel()], axis=1)]
    for side in (-3.0, 3.0):
        c, d = np.meshgrid(np.arange(-3.0, floor_to_x, 0.03), z)
        walls.append(np.stack([c.ravel(), np.full(c.size, side), d.ravel()], axis=1))
    pts = np.concatenate([floor, *walls])
    return pts + rng.normal(0.0, 0.004, pts.shape)


def _drops(model):
    return [h for h in model["hazards"] if h["type"] == "drop_off"]


def test_an_edge_with_the_floor_running_up_to_it_is_an_urgent_drop(config):
    model = understand(_room(), config.analysis, source={"kind": "file", "name": "ledge"}).model
    drops = _drops(model)
    assert drops, model["hazards"]
    near = min(drops, key=lambda h: h["distance"])
    assert near["distance"] == pytest.approx(1.6, abs=0.25)
    assert abs(near["bearing_deg"]) < 20
    assert near["evidence"] == "edge" and near["severity"] == "urgent"


def test_sparse_floor_returns_are_unknown_floor_never_an_urgent_drop(config):
    """A dark floor: beyond 1 metre only scattered patches return; no urgent drop, and the
    floor ahead is said to be unknown."""
    rng = np.random.default_rng(3)
    patches = rng.random((400, 400)) < 0.4

    def keep(xy):
        r = np.hypot(xy[:, 0], xy[:, 1])
        i = np.clip(((xy + 4.0) / 0.3).astype(int), 0, 399)
        return (r < 1.0) | patches[i[:, 0], i[:, 1]]

    model = understand(_room(floor_to_x=3.0, keep=keep), config.analysis,
                       source={"kind": "file", "name": "dark floor"}).model
    assert not [h for h in model["hazards"] if h["severity"] == "urgent"], model["hazards"]
    unknown = [h for h in _drops(model) if h.get("unknown_floor")]
    assert len(unknown) == 1                      # once, the nearest stretch ahead
    assert unknown[0]["evidence"] == "none" and abs(unknown[0]["bearing_deg"]) <= 45.0
    assert unknown[0]["severity"] == "warning"


@pytest.mark.parametrize("kind", ["drop_off", "stairs_down", "step_down"])
def test_a_drop_without_evidence_is_at_most_a_warning(kind):
    assert severity(kind, 1.0, 0.0) == "urgent"
    assert severity(kind, 1.0, 0.0, evidence=False) == "warning"
    assert severity(kind, 1.0, 120.0, evidence=False) != "urgent"


def test_severity_rises_with_nearness_and_ahead():
    assert severity("drop_off", 1.5, 10.0) == "urgent"
    assert severity("drop_off", 3.0, 10.0) == "warning"       # dangerous, ahead, under 4 m
    assert severity("drop_off", 6.0, 10.0) == "warning"
    assert severity("ramp_up", 6.0, 10.0) == "info"
    assert severity("step_up", 1.0, 0.0) == "warning"         # near ahead, but no drop
    assert severity("step_up", 1.0, 90.0) == "info"           # beside, not a drop
