"""Voxel-grid downsampling: the dense-grid count and the sort by key give the same centroids."""

from __future__ import annotations

import numpy as np
import pytest

from app.analysis import voxel
from app.analysis.voxel import voxel_downsample


@pytest.mark.parametrize("size", [0.04, 0.1, 0.5])
def test_the_dense_grid_and_the_sort_agree_bit_for_bit(monkeypatch, size: float) -> None:
    rng = np.random.default_rng(3)
    points = rng.uniform(-4.0, 4.0, (20000, 3)) * [1.0, 1.0, 0.4]
    points[1::7] = points[::7][: len(points[1::7])] + 0.001   # several points a voxel
    monkeypatch.setattr(voxel, "DENSE_CELLS_PER_POINT", 10**9)
    dense = voxel_downsample(points, size)
    monkeypatch.setattr(voxel, "DENSE_CELLS_PER_POINT", 0)
    sort = voxel_downsample(points, size)
    assert np.array_equal(dense[0], sort[0]) and np.array_equal(dense[1], sort[1])
    assert dense[1].sum() == len(points) and len(dense[0]) < len(points)


def test_each_centroid_is_the_mean_of_its_voxel() -> None:
    points = np.array([[0.01, 0.01, 0.01], [0.03, 0.03, 0.03], [0.51, 0.0, 0.0],
                       [-0.01, 0.0, 0.0]])
    centroids, counts = voxel_downsample(points, 0.1)
    # voxels by key: (-1, 0, 0), (0, 0, 0), (5, 0, 0)
    assert counts.tolist() == [1, 2, 1]
    assert np.allclose(centroids, [[-0.01, 0, 0], [0.02, 0.02, 0.02], [0.51, 0, 0]])


def _naive_keys(points: np.ndarray, size: float) -> tuple[np.ndarray, int]:
    cols = np.floor(points / size).astype(np.int64)
    cols -= cols.min(axis=0)
    dims = cols.max(axis=0) + 1
    return (cols[:, 0] * dims[1] + cols[:, 1]) * dims[2] + cols[:, 2], int(np.prod(dims))


@pytest.mark.parametrize("scale", [8.0, 1e6])   # a room (floating point), far away (integers)
def test_voxel_keys_are_the_integer_keys_near_and_far(scale: float) -> None:
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.0, 1.0, (5000, 3)) * [scale, scale / 2, 3.0]
    key, cells = voxel.voxel_keys(points, 0.04)
    want, want_cells = _naive_keys(points, 0.04)
    assert cells == want_cells and np.array_equal(key, want)
    assert key.min() >= 0 and key.max() < cells


@pytest.mark.parametrize("cells", [1000, 2**62])   # packed with the index, or argsort
def test_stable_order_is_the_stable_argsort(cells: int) -> None:
    rng = np.random.default_rng(6)
    key = rng.integers(0, min(cells, 50), 3000)     # many equal keys: the ties decide
    key[::11] = cells - 1
    order, sorted_key = voxel.stable_order(key, cells)
    assert np.array_equal(order, np.argsort(key, kind="stable"))
    assert np.array_equal(sorted_key, np.sort(key))
