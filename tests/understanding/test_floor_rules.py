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
    assert unknown and all(h["evidence"] == "none" for h in unknown)
    ahead = [h for h in unknown if abs(h["bearing_deg"]) <= 45.0]
    assert ahead and {h["severity"] for h in ahead} <= {"warning", "info"}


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


def _profile(treads, run=0.28, first=0.55, noise=0.004, per_m=400, seed=0):
    """Returns along a flight's profile: the floor, then a tread of ``run`` at each height."""
    rng = np.random.default_rng(seed)
    s = [np.linspace(0.2, first, int((first - 0.2) * per_m))]
    z = [np.zeros(len(s[0]))]
    for k, level in enumerate(treads):
        a = first + k * run
        s.append(np.linspace(a, a + run, int(run * per_m)))
        z.append(np.full(len(s[-1]), level))
    s, z = np.concatenate(s), np.concatenate(z)
    return s, z + rng.normal(0.0, noise, len(z))


@pytest.fixture(scope="module")
def fp(config):
    from app.understanding.params import detector_params

    return detector_params(config.analysis).floor_hazards


def test_a_flight_counts_its_consistent_riser_and_tread_pairs(fp):
    from app.understanding.floorhazards import flight

    s, z = _profile([0.094 * (k + 1) for k in range(5)])
    # the background above the top tread: a wall and clutter at odd heights
    rng = np.random.default_rng(1)
    bs = rng.uniform(2.0, 3.0, 300)
    s, z = np.r_[s, bs], np.r_[z, 0.47 + rng.uniform(0.1, 0.3, 300)]
    fl = flight(s, z, 0.59, fp)
    assert fl is not None and fl.steps == 5
    assert fl.rise == pytest.approx(0.094, abs=0.01)
    assert fl.first_riser == pytest.approx(0.55, abs=0.05)


def test_a_kerb_or_a_slope_is_no_flight(fp):
    from app.understanding.floorhazards import flight

    s, z = _profile([0.075])                       # a kerb: one level up, a pavement
    s2 = np.linspace(0.83, 3.0, 900)
    s, z = np.r_[s, s2], np.r_[z, 0.075 + 0.03 * (s2 - 0.83)]   # ... that slopes gently
    fl = flight(s, z, 0.75, fp)
    assert fl is None or fl.steps < 2
    ramp = np.linspace(0.3, 3.0, 1200)
    fl = flight(ramp, 0.1 * ramp, 0.75, fp)        # a 10 % slope
    assert fl is None or fl.steps < 2


def test_rises_out_of_range_or_inconsistent_end_the_flight(fp):
    from app.understanding.floorhazards import flight

    fl = flight(*_profile([0.30, 0.60, 0.90]), 0.75, fp)         # 30 cm "rises": furniture
    assert fl is None or fl.steps < 2
    fl = flight(*_profile([0.10, 0.20, 0.30, 0.50]), 0.75, fp)   # a 20 cm jump after 10s
    assert fl is not None and fl.steps == 3


def test_unknown_floor_kerbs_and_slopes_are_said_as_such(config):
    from app.phrasing import Phraser

    say = Phraser.from_config(config.speech).hazard
    where = {"distance": 1.4, "bearing_deg": 0.0, "severity": "warning"}
    assert say({"type": "drop_off", "unknown_floor": True, "height": 0.0, **where}) \
        .startswith("Unknown floor")
    assert say({"type": "step_down", "kerb": True, "height": -0.08, **where}) \
        .startswith("Kerb down")
    assert "12 percent slope" in say({"type": "ramp_up", "gradient_percent": 12,
                                      "height": 0.1, **where})


def test_a_flight_whose_lowest_treads_are_hidden_counts_them(fp):
    """Seen from a high sensor close by, the first two treads lie in its blind zone: the
    flight starts at the third (three rises up) and the hidden two count as steps."""
    from app.understanding.floorhazards import flight

    rise = 0.16
    fl = flight(*_profile([rise * (k + 3) for k in range(4)], first=1.1), 1.8, fp)
    assert fl is not None and fl.steps == 6
    assert fl.rise == pytest.approx(rise, abs=0.01)
    assert fl.top == pytest.approx(6 * rise, abs=0.01)
    assert fl.first_riser == pytest.approx(1.1 - 2 * 0.28, abs=0.08)


def test_hidden_treads_need_three_seen_and_a_whole_number_of_rises(fp):
    from app.understanding.floorhazards import flight

    # two treads seen only: a table beside a chair's seat as much as a flight
    fl = flight(*_profile([0.48, 0.64], first=1.1), 1.8, fp)
    assert fl is None or fl.steps < 2
    # the first seen 2.5 rises up: no whole number of hidden treads, no flight from there
    fl = flight(*_profile([0.40, 0.56, 0.72, 0.88], first=1.1), 1.8, fp)
    assert fl is None or fl.steps < 2


def test_a_flight_seen_from_its_side_is_profiled_along_its_treads(config, fp):
    """A flight rising along y, seen from its side: its side face (a wall of returns at one x,
    from the floor to every tread) tilts a plane fitted to all returns across the flight;
    the cells' tops give the way up, and the profile along it counts every step."""
    from app.analysis.grid import GridSpec
    from app.understanding.floorhazards import flight
    from app.understanding.floorlevels import region_profile

    spec = GridSpec.around_user(config.analysis)
    rng = np.random.default_rng(2)
    rise, run, steps = 0.18, 0.3, 8
    tx, ty = rng.uniform(2.0, 3.0, 6000), rng.uniform(0.0, steps * run, 6000)
    treads = np.stack([tx, ty, rise * (np.floor(ty / run) + 1)], axis=1)
    fy = rng.uniform(0.0, steps * run, 3000)                    # the side face at x = 2
    face = np.stack([np.full(fy.size, 2.0), fy, rng.uniform(0, 1, fy.size)
                     * rise * (np.floor(fy / run) + 1)], axis=1)
    pts = np.concatenate([treads, face]) + rng.normal(0.0, 0.003, (9000, 3))
    flat, inside = spec.cells(pts[:, :2])
    size = spec.shape[0] * spec.shape[1]
    region = (np.bincount(flat[inside], minlength=size) > 0).reshape(spec.shape)
    keep = np.ones(len(pts), dtype=bool)
    s, z = region_profile(region, spec, pts, flat, inside, keep)
    assert np.ptp(s) > 0.8 * steps * run              # along the flight, all of it
    fl = flight(s, z, 1.7, fp)
    assert fl is not None and fl.steps == steps
    assert fl.rise == pytest.approx(rise, abs=0.01)
    s, z = region_profile(region, spec, pts, flat, inside, keep, tops_m=None)   # all returns
    fl = flight(s, z, 1.7, fp)
    assert fl is None or fl.steps < steps


def test_medians_are_each_cells_middle_value():
    from app.understanding.floorlevels import medians

    rng = np.random.default_rng(4)
    flat = rng.integers(0, 50, 3000)
    h = np.round(rng.normal(0.0, 0.3, 3000), 4)
    med, n = medians(flat, h, 60)
    assert np.array_equal(n, np.bincount(flat, minlength=60))
    for c in range(60):
        v = np.sort(h[flat == c])
        assert (np.isnan(med[c]) if len(v) == 0 else med[c] == v[len(v) // 2])
    empty_med, empty_n = medians(np.zeros(0, dtype=np.int64), np.zeros(0), 5)
    assert np.isnan(empty_med).all() and not empty_n.any()
