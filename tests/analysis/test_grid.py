"""The floor map's projection: each height band counted per cell, in one pass or block by
block."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.analysis.grid import OBSTACLE, UNKNOWN, WALKABLE, GridSpec, add_points, project
from app.config import load_config


def _points(rng: np.random.Generator, n: int, cfg) -> np.ndarray:
    """Points over and beyond the grid, many exactly on the edges of the height bands."""
    pts = rng.uniform(-1.2 * cfg.grid_radius_m, 1.2 * cfg.grid_radius_m, (n, 3))
    edges = [-cfg.floor_tolerance_m, cfg.floor_tolerance_m, cfg.obstacle_min_height_m,
             cfg.z_max_m, 0.0, -1.0, 2.5, 0.03]
    pts[:, 2] = rng.choice(edges, n) + rng.choice([0.0, 0.0, 1e-9, -1e-9], n)
    return pts


def _by_mask(pts: np.ndarray, cfg) -> dict[str, np.ndarray]:
    """The counts of each layer, one mask each (the layers' definition)."""
    spec = GridSpec.around_user(cfg)
    flat, inside = spec.cells(pts[:, :2])
    h = pts[:, 2]
    tol, low_top = cfg.floor_tolerance_m, cfg.obstacle_min_height_m
    masks = {"floor": np.abs(h) <= tol, "obstacle": (h > low_top) & (h <= cfg.z_max_m),
             "below": h < -tol, "low": (h > tol) & (h <= low_top)}
    size = spec.shape[0] * spec.shape[1]
    return {k: np.bincount(flat[m & inside], minlength=size).reshape(spec.shape)
            for k, m in masks.items()}


@pytest.mark.parametrize("obstacle_min", [0.05, 0.02])   # bands apart, and overlapping
def test_projection_counts_each_band_as_its_definition(obstacle_min: float) -> None:
    cfg = dataclasses.replace(load_config().analysis, obstacle_min_height_m=obstacle_min)
    pts = _points(np.random.default_rng(1), 60000, cfg)
    grid = project(pts, cfg)
    want = _by_mask(pts, cfg)
    for layer in ("floor", "obstacle", "below", "low"):
        assert np.array_equal(getattr(grid, layer), want[layer]), layer
    assert grid.floor.sum() > 0 and grid.below.sum() > 0 and grid.obstacle.sum() > 0
    assert (grid.low.sum() > 0) == (obstacle_min > cfg.floor_tolerance_m)
    obstacle = want["obstacle"] >= cfg.min_obstacle_points
    assert (grid.cells[obstacle] == OBSTACLE).all()
    assert (grid.cells[~obstacle & (want["floor"] > 0)] == WALKABLE).all()
    assert (grid.cells[~obstacle & (want["floor"] == 0)] == UNKNOWN).all()


def test_blocks_added_one_by_one_make_the_map_of_them_all() -> None:
    cfg = load_config().analysis
    pts = _points(np.random.default_rng(2), 30000, cfg)
    grid = project(pts[:100], cfg)
    inside = [add_points(grid, pts[k:k + 3000], cfg) for k in range(100, len(pts), 3000)]
    whole = project(pts, cfg)
    for layer in ("cells", "floor", "obstacle", "below", "low"):
        assert np.array_equal(getattr(grid, layer), getattr(whole, layer)), layer
    spec = GridSpec.around_user(cfg)
    assert sum(inside) == int(spec.cells(pts[100:, :2])[1].sum())


def test_cells_are_the_row_and_column_of_each_point() -> None:
    cfg = load_config().analysis
    spec = GridSpec.around_user(cfg)
    pts = _points(np.random.default_rng(3), 20000, cfg)
    pts[:50, 0] = spec.origin[0] + np.arange(50) * spec.resolution   # on cell edges
    flat, inside = spec.cells(pts[:, :2])
    col = np.floor((pts[:, 0] - spec.origin[0]) / spec.resolution).astype(np.int64)
    row = np.floor((pts[:, 1] - spec.origin[1]) / spec.resolution).astype(np.int64)
    want = (row >= 0) & (row < spec.shape[0]) & (col >= 0) & (col < spec.shape[1])
    assert np.array_equal(inside, want) and 0 < want.sum() < len(pts)
    assert np.array_equal(flat[inside], (row * spec.shape[1] + col)[inside])
