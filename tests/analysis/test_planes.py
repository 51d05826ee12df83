"""Plane detection: the least-squares fit, the scores of the hypotheses, the planes of a box."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.analysis.planes import _cross, _Scores, detect_planes, fit_plane
from app.config import load_config


@pytest.mark.parametrize("far", [0.0, 1e5])   # near the sensor, and a hundred kilometres off
def test_fit_plane_recovers_a_tilted_plane_anywhere(far: float) -> None:
    rng = np.random.default_rng(1)
    normal = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])
    u = np.cross(normal, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    centre = np.array([far, -far / 2, 1.5])
    ab = rng.uniform(-3.0, 3.0, (2000, 2))
    pts = centre + ab[:, :1] * u + ab[:, 1:] * v + rng.normal(0, 0.002, (2000, 1)) * normal
    n, d = fit_plane(pts)
    n, d = (n, d) if n @ normal > 0 else (-n, -d)
    assert np.degrees(np.arccos(min(1.0, float(n @ normal)))) < 0.05
    assert abs(n @ centre + d) < 0.002      # the plane passes through the patch


@pytest.mark.parametrize("hypotheses", [1, 24, 25, 26, 250])   # chunks: partial, whole, more
def test_scores_count_the_sample_points_near_each_hypothesis(hypotheses: int) -> None:
    rng = np.random.default_rng(2)
    sample = rng.uniform(-2, 2, (3000, 3)).astype(np.float32)
    normals = rng.normal(size=(hypotheses, 3))
    normals = (normals / np.linalg.norm(normals, axis=1)[:, None]).astype(np.float32)
    offsets = rng.uniform(-1, 1, hypotheses).astype(np.float32)
    got = _Scores().score(normals, offsets, sample, np.float32(0.05))
    want = [(np.abs(sample @ n + o) < np.float32(0.05)).sum() for n, o in zip(normals, offsets,
                                                                              strict=True)]
    assert got.tolist() == [int(w) for w in want]
    assert got.max() > 0


def _box(rng: np.random.Generator) -> np.ndarray:
    """Floor (z = -1.2), ceiling (z = 1.3) and two walls (x = 3, y = -2), noisy, shuffled."""
    def face(fixed: int, value: float, n: int) -> np.ndarray:
        p = rng.uniform([-1, -2, -1.2], [3, 2.5, 1.3], (n, 3))
        p[:, fixed] = value + rng.normal(0, 0.005, n)
        return p
    pts = np.concatenate([face(2, -1.2, 6000), face(2, 1.3, 4000), face(0, 3.0, 3000),
                          face(1, -2.0, 2000)])
    return pts[rng.permutation(len(pts))]


def test_detect_planes_finds_the_faces_of_a_box_and_gives_each_point_once() -> None:
    cfg = load_config().analysis
    pts = _box(np.random.default_rng(4))
    planes = detect_planes(pts, cfg, cfg.seed)
    assert len(planes) == 4
    members = np.concatenate([p.inliers for p in planes])
    assert len(np.unique(members)) == len(members)
    found = sorted((int(np.argmax(np.abs(p.normal))), round(abs(p.offset), 2), len(p.inliers))
                   for p in planes)
    assert [(axis, d) for axis, d, _ in found] == [(0, 3.0), (1, 2.0), (2, 1.2), (2, 1.3)]
    # a return at a corner goes to the face found first
    assert all(abs(n - want) < 0.05 * want
               for (*_, n), want in zip(found, [3000, 2000, 6000, 4000], strict=True))
    again = detect_planes(pts, cfg, cfg.seed)
    assert all(np.array_equal(a.inliers, b.inliers) and np.array_equal(a.normal, b.normal)
               for a, b in zip(planes, again, strict=True))


def test_detect_planes_segments_only_the_candidates() -> None:
    cfg = dataclasses.replace(load_config().analysis, min_plane_points=100)
    pts = _box(np.random.default_rng(5))
    below = pts[:, 2] < -1.0
    planes = detect_planes(pts, cfg, cfg.seed, candidates=below)
    assert planes and all(below[p.inliers].all() for p in planes)
    assert abs(abs(planes[0].offset) - 1.2) < 0.01


def test_the_screened_best_hypothesis_scores_as_the_best_of_all() -> None:
    rng = np.random.default_rng(6)
    sample = _box(rng)[:4000].astype(np.float32)
    # hypotheses through triples of sample points: many on a face, most across faces
    tri = sample[rng.integers(0, len(sample), (250, 3))].astype(np.float64)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    offsets = -np.einsum("ij,ij->i", normals, tri[:, 0])
    n32, o32, dist = normals.astype(np.float32), offsets.astype(np.float32), np.float32(0.03)
    work = _Scores()
    full = work.score(n32, o32, sample, dist)
    best = work.best(n32, o32, sample, dist)
    assert full[best] >= 0.97 * full.max() and full.max() > 10 * np.median(full)
    # a few hypotheses are all scored on the whole sample: the first of the best
    assert work.best(n32[:20], o32[:20], sample, dist) == int(np.argmax(full[:20]))


def test_each_plane_holds_every_point_left_near_it_when_refit_on_a_subset() -> None:
    cfg = load_config().analysis
    pts = np.concatenate([_box(np.random.default_rng(k)) for k in (7, 8)])   # 30,000 points
    planes = detect_planes(pts, cfg, cfg.seed)
    left = np.ones(len(pts), dtype=bool)
    for p in planes:
        near = np.abs(pts @ p.normal + p.offset) < cfg.ransac_distance_m
        assert np.array_equal(p.inliers, np.flatnonzero(near & left))
        left[p.inliers] = False
    assert len(planes) == 4


def test_the_cross_products_are_numpys_bit_for_bit() -> None:
    rng = np.random.default_rng(9)
    u, v = rng.normal(size=(1000, 3)) * 5, rng.normal(size=(1000, 3))
    assert np.array_equal(_cross(u, v), np.cross(u, v))
