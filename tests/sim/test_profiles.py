"""Sensor profiles and the effects of real sensors: each changes what it should, and the
default profile is exactly the scanner.md model."""

from __future__ import annotations

import numpy as np
import pytest

from app.config import load_config
from app.errors import InputError
from app.sim import profiles as prof
from app.sim.profiles import PROFILES, Effects, get_profile
from app.sim.scene import load_scene
from app.sim.simulator import BODY, Simulator
from app.sim.truth import ground_truth
from tests.conftest import SCENES

SEMINAR = next(p for p in SCENES if p.stem == "seminar_room")
CORRIDOR = next(p for p in SCENES if p.stem == "corridor_doors")


@pytest.fixture(scope="module")
def cfg():
    return load_config()


def _sim(cfg, path, name):
    return Simulator(load_scene(path), cfg.scanner, profile=get_profile(name))


def test_the_default_profile_is_the_plain_simulator(cfg):
    a = Simulator(load_scene(SEMINAR), cfg.scanner).scan(seed=2)
    b = _sim(cfg, SEMINAR, "utm30lx").scan(seed=2)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.labels, b.labels)


def test_unknown_profile_is_one_line():
    with pytest.raises(InputError, match="--profile sonar: no such sensor profile"):
        get_profile("sonar")
    with pytest.raises(InputError):
        prof.profile_names("utm30lx,nope")
    assert prof.profile_names("all") == list(PROFILES)


def test_real_effects_change_the_cloud_and_add_the_body(cfg):
    plain = _sim(cfg, SEMINAR, "utm30lx").scan(seed=0)
    real = _sim(cfg, SEMINAR, "utm30lx-real").scan(seed=0)
    again = _sim(cfg, SEMINAR, "utm30lx-real").scan(seed=0)
    assert np.array_equal(real.points, again.points)                 # seeded
    assert np.count_nonzero(real.labels == BODY) > 1000              # the lowest rays
    body = real.points[real.labels == BODY]
    assert np.linalg.norm(body, axis=1).max() < 1.0 and body[:, 2].max() < 0
    assert len(real) != len(plain)
    moved = np.abs(np.linalg.norm(real.points[:1000], axis=1)
                   - np.linalg.norm(plain.points[:1000], axis=1))
    assert 0 < np.median(moved) < 0.05


def test_depth_camera_sees_ahead_within_five_metres_from_its_mount(cfg):
    sim = _sim(cfg, SEMINAR, "depth-camera")
    assert sim.pose.height == pytest.approx(1.3)
    c = sim.scan(seed=0)
    r = np.linalg.norm(c.points, axis=1)
    assert len(c) > 10_000 and r.min() >= 0.3 - 0.05 and r.max() <= 5.0 + 0.1
    a = np.radians(25.0)                      # back into the camera's own (pitched) frame
    x = c.points[:, 0] * np.cos(a) - c.points[:, 2] * np.sin(a)
    az = np.degrees(np.arctan2(c.points[:, 1], x))
    assert np.abs(az).max() < 87 / 2 + 0.5                                # its field of view
    assert np.count_nonzero(c.labels == "ceiling") < 0.05 * len(c)        # rarely in view


def test_lidar16_sees_no_ground_near_its_foot(cfg):
    sim = _sim(cfg, SEMINAR, "lidar16")
    assert sim.pose.height == pytest.approx(1.7)
    c = sim.scan(seed=0)
    hits, part = sim.ideal_hits()
    floor = hits[(sim.labels[part] == "floor") & (np.abs(hits[:, 2]) < 0.01)]
    # the lowest beam, 15 degrees down from 1.7 m (the scene tilts it 2 degrees), meets the
    # main floor 5.5 m out or farther
    far = np.hypot(*(floor[:, :2] - sim.pose.position).T)
    assert len(floor) > 0 and far.min() > 5.0
    c64 = _sim(cfg, SEMINAR, "lidar64").scan(seed=0)
    assert len(c64) > 3 * len(c)


def test_truth_per_profile_marks_what_the_sensor_cannot_see(cfg):
    full = ground_truth(_sim(cfg, CORRIDOR, "utm30lx"), cfg.analysis)
    cam = ground_truth(_sim(cfg, CORRIDOR, "depth-camera"), cfg.analysis)
    assert all(d["seen"] for d in full["doors"])
    assert sum(d["seen"] for d in cam["doors"]) < len(cam["doors"])
    assert cam["sensor_height"] == pytest.approx(1.3)


def test_noise_grows_with_range():
    e = Effects(noise_sigma_m=0.005, noise_per_m=0.002)
    rng = np.random.default_rng(0)
    near = prof.noisy(np.full(5000, 2.0), e, rng) - 2.0
    far = prof.noisy(np.full(5000, 20.0), e, rng) - 20.0
    assert far.std() > 3 * near.std()
    assert np.abs(far).max() <= 3 * (0.005 + 0.04) + 1e-9


def test_mixed_pixels_lie_between_the_two_surfaces():
    r = np.array([[2.0, 2.0, 2.0, 6.0, 6.0, 6.0]] * 200)
    out = prof.mixed_pixels(r, Effects(mixed_pixel=1.0), np.random.default_rng(1))
    changed = out != r
    assert changed[:, 3].all() and not changed[:, [0, 1, 2, 4, 5]].any()
    assert (out[:, 3] >= 2.0).all() and (out[:, 3] <= 6.0).all()
    assert prof.mixed_pixels(r, Effects(), np.random.default_rng(1)) is r


def test_dropouts_on_dark_shiny_and_grazing_returns():
    labels = np.array(["wall"] * 4000 + ["person"] * 4000 + ["pole"] * 4000)
    cos = np.ones(len(labels))
    e = Effects(dark_dropout=0.5, shiny_dropout=0.3, grazing_dropout=0.8)
    lost = prof.dropped(labels, cos, e, 0.0, np.random.default_rng(0))
    assert lost[:4000].mean() == 0 and 0.4 < lost[4000:8000].mean() < 0.6
    assert 0.2 < lost[8000:].mean() < 0.4
    graze = prof.dropped(labels[:4000], np.full(4000, np.cos(np.radians(89))), e, 0.0,
                         np.random.default_rng(0))
    assert graze.mean() > 0.6


def test_the_body_is_hit_by_rays_going_down_and_not_by_level_ones():
    e = Effects(body_radius_m=0.2, body_offset_m=(-0.2, 0.0), body_top_m=0.25)
    down = np.array([[0.0, 0.0, -1.0], [0.6, 0.0, -0.8], [1.0, 0.0, 0.0]])
    down /= np.linalg.norm(down, axis=1, keepdims=True)
    r = prof.body_range(down, 1.2, e)
    assert r[0] == pytest.approx(0.25) and np.isinf(r[1]) and np.isinf(r[2])


def test_sway_turns_rays_by_about_its_amplitude():
    d = np.tile([1.0, 0.0, 0.0], (1000, 1))
    t = np.linspace(0, 7.5, 1000)
    out = prof.sway(d, t, Effects(sway_deg=1.0, sway_period_s=3.0), phase=0.3)
    ang = np.degrees(np.arccos(np.clip(out @ [1.0, 0.0, 0.0], -1, 1)))
    assert 0.5 < ang.max() < 1.6 and np.allclose(np.linalg.norm(out, axis=1), 1.0)


def test_glass_doors_pass_most_beams(cfg, tmp_path):
    text = ("room: {outline: [[0,0],[6,0],[6,4],[0,4]], height: 2.6}\n"
            "scanner: {position: [3, 1.5], height: 1.0}\n"
            "openings:\n  - {type: door, wall: 2, at: 3, width: 1.0, glass: true}\n")
    p = tmp_path / "glass.yaml"
    p.write_text(text, encoding="utf-8")
    plain = Simulator(load_scene(p), cfg.scanner).scan(seed=0)
    real = Simulator(load_scene(p), cfg.scanner, profile=get_profile("utm30lx-real")).scan(0)
    assert np.count_nonzero(plain.labels == "door") == 0                # glass passes
    assert 0 < np.count_nonzero(real.labels == "door") < 2000           # a few come back


def test_the_floor_is_out_of_sight_where_a_lidar_s_lowest_beams_meet_the_walls(cfg):
    """Development seed 0 is a room where all of a 16-beam lidar's rings hit the walls: its
    ideal scan holds no floor return, so evaluate scores no floor there; the laser sees it."""
    from app.sim.generate import generated_scene

    scene = generated_scene(0)
    ring = ground_truth(Simulator(scene, cfg.scanner, profile=get_profile("lidar16")),
                        cfg.analysis)
    laser = ground_truth(Simulator(scene, cfg.scanner), cfg.analysis)
    assert ring["floor_returns"] < 50 and not ring["floor_in_sight"]
    assert laser["floor_returns"] > 1000 and laser["floor_in_sight"]
