"""The simulated scanner: return counts, floor height, noise, labels, windows, determinism."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from app.sim.scene import ScannerPose
from app.sim.simulator import pose_matrix
from tests.conftest import ROOT, scan, scene_path, simulator


def test_closed_room_gives_the_papers_number_of_returns():
    cloud = scan(scene_path("stairs_up"))            # a closed room with no windows
    assert 300_000 <= len(cloud) <= 335_000
    cloud = scan(scene_path("seminar_room"))
    assert 300_000 <= len(cloud) <= 335_000


def test_floor_points_lie_at_minus_the_scanner_height():
    cloud = scan(scene_path("seminar_room"))
    z = cloud.points[cloud.labels == "floor", 2]
    assert abs(np.median(z) + 0.75) < 0.003
    assert np.percentile(np.abs(z + 0.75), 99) < 0.03


def test_noise_statistics_match_the_contract(config):
    sim = simulator(scene_path("seminar_room"))
    exact = sim.scan_lines(noise=False).ranges_m
    noisy = sim.scan_lines(seed=5).ranges_m
    both = np.isfinite(exact) & np.isfinite(noisy)
    err = (noisy - exact)[both]
    assert 0.009 < err.std() < 0.011                  # sigma about 1 centimetre under 10 m
    assert np.abs(err).max() <= 0.03 + 1e-6           # never more than 3 centimetres
    dropped = np.isnan(noisy) & np.isfinite(exact)
    assert 0.007 < dropped.sum() / np.isfinite(exact).sum() < 0.013   # about 1 % drop-outs


def test_labels_match_the_geometry():
    sim = simulator(scene_path("seminar_room"))
    cloud = scan(scene_path("seminar_room"))
    rot, trans = pose_matrix(sim.pose)
    world = cloud.points @ rot.T + trans
    ceiling = world[cloud.labels == "ceiling", 2]
    assert abs(np.median(ceiling) - 2.7) < 0.01
    walls = world[cloud.labels == "wall"]
    near_wall = np.minimum.reduce([np.abs(walls[:, 0]), np.abs(walls[:, 0] - 7),
                                   np.abs(walls[:, 1]), np.abs(walls[:, 1] - 5)])
    assert np.percentile(near_wall, 95) < 0.07        # on the walls' faces (and door jambs)
    table = world[cloud.labels == "table"]
    assert np.all((table[:, 2] < 0.76) & (np.abs(table[:, 0] - 4.2) < 0.75))


def test_windows_return_nothing():
    """Beams through a window's glass go on; no return comes from the opening itself."""
    sim = simulator(scene_path("seminar_room"))
    cloud = scan(scene_path("seminar_room"))
    rot, trans = pose_matrix(sim.pose)
    world = cloud.points @ rot.T + trans
    # window 1 is in wall 1 (x = 7) from y = 1.9 to 3.1, z 0.9 to 2.1
    pane = ((np.abs(world[:, 0] - 7.0) < 0.06) & (world[:, 1] > 2.0) & (world[:, 1] < 3.0)
            & (world[:, 2] > 1.0) & (world[:, 2] < 2.0))
    assert pane.sum() == 0
    # a beam aimed at the middle of the pane goes through: nothing returns
    target = np.array([7.0, 2.5, 1.5]) - trans
    direction = (target @ rot) / np.linalg.norm(target)
    r, _ = sim.cast(np.zeros((1, 3)), direction[None, :])
    assert not np.isfinite(r[0])
    wall = np.array([7.0, 1.0, 1.5]) - trans           # the same wall beside the window
    r, part = sim.cast(np.zeros((1, 3)), ((wall @ rot) / np.linalg.norm(wall))[None, :])
    assert abs(r[0] - np.linalg.norm(wall)) < 0.01 and sim.parts[part[0]].label == "wall"
    assert "window" in set(cloud.labels)               # its frame returns


def test_same_seed_same_cloud_other_seed_other_noise():
    sim = simulator(scene_path("living_room"))
    a, b, c = sim.scan(seed=1), sim.scan(seed=1), sim.scan(seed=2)
    assert np.array_equal(a.points, b.points)
    assert not np.array_equal(a.points, c.points)


def test_simulate_command_is_byte_for_byte_repeatable(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"c{k}.ply"
        labels = tmp_path / f"l{k}.npy"
        proc = subprocess.run([sys.executable, "-m", "app", "simulate",
                               scene_path("two_rooms"), "--out", str(out), "--labels",
                               str(labels), "--seed", "7"], capture_output=True, cwd=ROOT,
                              timeout=120)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout == b""
        outs.append((out.read_bytes(), np.load(labels)))
    assert outs[0][0] == outs[1][0]
    assert len(outs[0][1]) > 300_000 and set(outs[0][1]) >= {"floor", "wall", "table"}


def test_tilted_scanner_tilts_the_floor():
    sim = simulator(scene_path("seminar_room"))
    tilted = sim.with_pose(dataclasses.replace(sim.pose, tilt=(3.0, 0.0)))
    cloud = tilted.scan(seed=0)
    floor = cloud.points[cloud.labels == "floor"]
    _, _, vt = np.linalg.svd(floor - floor.mean(axis=0), full_matrices=False)
    angle = np.degrees(np.arccos(abs(vt[2] @ [0, 0, 1])))
    assert 2.5 < angle < 3.5


def test_line_ranges_is_one_exact_line():
    sim = simulator(scene_path("seminar_room"))
    r = sim.line_ranges(np.zeros(1081))
    assert r.shape == (1081,)
    assert abs(r[540] - 1.95) < 0.01                   # straight up to the ceiling at 2.7 m
    pose = ScannerPose(position=(3.5, 2.5), height=0.75)
    assert sim.with_pose(pose).line_ranges(np.zeros(1081))[900] == pytest.approx(3.5, abs=0.01)
