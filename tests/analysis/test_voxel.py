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
