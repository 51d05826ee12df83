"""Voxel-grid downsampling: every point in a voxel replaced by their centroid (paper step 1)."""

from __future__ import annotations

import numpy as np

DENSE_CELLS_PER_POINT = 4
"""A cloud whose bounding box holds at most this many voxels a point (a large scan of a room)
is counted on the dense grid of that box, with no sort."""


def voxel_downsample(points: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray]:
    """Replace the points of each occupied voxel by their centroid.

    The grid is anchored at the origin (voxel ``floor(p / size)``), so the same point always
    lands in the same voxel, and the output order is sorted by voxel key: deterministic. A
    dense cloud is counted on the grid of its bounding box in one pass, a sparse one (far
    returns, few points) sorted by key; both give the same result, bit for bit.

    Args:
        points: ``(N, 3)`` float points, metres.
        size: voxel edge, metres.

    Returns:
        ``(centroids, counts)``: ``(M, 3)`` float64 and ``(M,)`` int64 points per voxel.
    """
    n = points.shape[0]
    if n == 0:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    inv = 1.0 / size
    cols = [np.floor(points[:, i] * inv).astype(np.int64) for i in range(3)]
    lo = [c.min() for c in cols]
    dims = [int(c.max() - m) + 1 for c, m in zip(cols, lo, strict=True)]
    key = (cols[0] - lo[0]) * (dims[1] * dims[2]) + (cols[1] - lo[1]) * dims[2] + (cols[2] - lo[2])
    cells = dims[0] * dims[1] * dims[2]
    if cells <= DENSE_CELLS_PER_POINT * n:
        return _dense(points, key, cells)
    if cells < 2**31:
        key = key.astype(np.int32)   # sorting 32-bit keys is about twice as fast
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    first = np.empty(n, dtype=bool)
    first[0] = True
    np.not_equal(sorted_key[1:], sorted_key[:-1], out=first[1:])
    group = np.cumsum(first) - 1
    m = int(group[-1]) + 1
    counts = np.bincount(group, minlength=m)
    out = np.empty((m, 3))
    for i in range(3):
        out[:, i] = np.bincount(group, weights=points[order, i], minlength=m)
    out /= counts[:, None]
    return out, counts


def _dense(points: np.ndarray, key: np.ndarray, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`voxel_downsample` on the dense grid of ``cells`` keys: the occupied voxels in
    increasing key order, each one's sum in the points' input order (as the stable sort)."""
    counts = np.bincount(key, minlength=cells)
    occupied = np.flatnonzero(counts)
    m = len(occupied)
    lut = np.empty(cells, dtype=np.int64)
    lut[occupied] = np.arange(m)
    group = lut[key]
    out = np.empty((m, 3))
    for i in range(3):
        out[:, i] = np.bincount(group, weights=points[:, i], minlength=m)
    counts = counts[occupied]
    out /= counts[:, None]
    return out, counts
