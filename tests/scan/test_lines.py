"""Scan-line assembly: the paper's Eq. 1 in the scanner.md mounting, calibration, streaming."""

from __future__ import annotations

import dataclasses

import numpy as np

from app.scan.lines import ScanLines, assemble, beam_angles_deg, beam_rays, concat, interpolate_phi


def _lines(geom, ranges, phi):
    n = ranges.shape[0]
    return ScanLines(stamp_ms=np.arange(n) * 25.0, ranges_m=ranges.astype(np.float32),
                     phi_deg=phi)


def test_front_step_points_straight_up_and_ends_point_down(config):
    geom = config.scanner
    beta = beam_angles_deg(geom)
    assert beta[540] == 0 and beta[0] == -135 and beta[-1] == 135
    cloud = assemble(_lines(geom, np.full((1, 1081), 2.0), np.zeros((1, 1081))), geom)
    up = cloud.points[540]
    assert np.allclose(up, [0, 0, 2.0], atol=1e-9)
    # beta = +90 (step 900) is horizontal at azimuth phi; beta = -90 (step 180) at phi + 180
    assert np.allclose(cloud.points[900], [2.0, 0, 0], atol=1e-9)
    assert np.allclose(cloud.points[180], [-2.0, 0, 0], atol=1e-9)


def test_servo_angle_turns_the_scan_plane(config):
    geom = config.scanner
    cloud = assemble(_lines(geom, np.full((1, 1081), 1.0), np.full((1, 1081), 90.0)), geom)
    assert np.allclose(cloud.points[900], [0, 1.0, 0], atol=1e-9)
    flipped = dataclasses.replace(geom, phi_sign=-1)
    c2 = assemble(_lines(flipped, np.full((1, 1081), 1.0), np.full((1, 1081), 90.0)), flipped)
    assert np.allclose(c2.points[900], [0, -1.0, 0], atol=1e-9)


def test_no_returns_are_dropped(config):
    geom = config.scanner
    r = np.full((2, 1081), 3.0)
    r[0, :10] = 0.0            # SCIP error codes come as 0
    r[1, 5] = np.nan
    r[1, 6] = 0.05             # under the minimum range
    r[1, 7] = 31.0             # beyond the maximum range
    cloud = assemble(_lines(geom, r, np.zeros((2, 1081))), geom)
    assert len(cloud) == 2 * 1081 - 13
    assert set(np.unique(cloud.line)) == {0, 1}


def test_interpolation_gives_each_beam_its_own_angle(config):
    geom = config.scanner
    start = geom.servo_start_position
    t = np.array([0.0, 100.0])
    pos = np.array([start, start + 100])
    phi = interpolate_phi(np.array([0.0, 50.0, 100.0, 200.0]), t, pos, geom)
    assert np.allclose(phi, [0, 50 * geom.servo_deg_per_unit, 100 * geom.servo_deg_per_unit,
                             100 * geom.servo_deg_per_unit])


def test_optical_offset_and_tilt_move_the_rays(config):
    geom = dataclasses.replace(config.scanner, optical_offset_m=(0.05, 0.02))
    origins, _ = beam_rays(np.zeros((1, 1081)), geom)
    assert np.allclose(origins[0, 0], [0.05, 0, 0.02])
    tilted = dataclasses.replace(config.scanner, axis_tilt_deg=(0.0, 5.0))
    _, d = beam_rays(np.zeros((1, 1081)), tilted)
    assert abs(np.degrees(np.arccos(d[0, 540] @ [0, 0, 1])) - 5.0) < 1e-6


def test_blocks_stream_and_concat(config):
    geom = config.scanner
    a = _lines(geom, np.full((3, 1081), 2.0), np.zeros((3, 1081)))
    b = _lines(geom, np.full((2, 1081), 2.0), np.full((2, 1081), 10.0))
    whole = assemble(concat([a, b]), geom)
    parts = [assemble(a, geom), assemble(b, geom, first_line=3)]
    assert np.allclose(whole.points, np.concatenate([p.points for p in parts]))
    assert np.array_equal(whole.line, np.concatenate([p.line for p in parts]))
