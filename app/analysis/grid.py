"""The floor map of the paper's Fig. 5 (paper step 4, projection).

Points in the user frame are binned into square cells around the user. A cell is an obstacle
``#`` when enough points lie in it between a small height above the floor and ``z_max`` (table
tops and shelves too, whose floor is visible below), walkable ``.`` when the floor was seen
there and nothing stands above it, and unknown ``?`` when the floor was never seen (occluded,
out of range, the blind cone under the scanner): what is behind an obstacle from the scanner is
unknown, never walkable, because no floor return comes from there. Hazard cells ``!`` are
filled in by the detectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.config import AnalysisConfig

WALKABLE, OBSTACLE, HAZARD, UNKNOWN = ord("."), ord("#"), ord("!"), ord("?")


@dataclass(frozen=True)
class GridSpec:
    """Cell geometry: ``resolution`` metres, user-frame ``origin`` of cell (0, 0)'s lower-left
    corner, ``shape`` (rows along y, columns along x)."""

    resolution: float
    origin: tuple[float, float]
    shape: tuple[int, int]

    @classmethod
    def around_user(cls, cfg: AnalysisConfig) -> GridSpec:
        """The fixed square grid of radius ``grid_radius_m`` centred on the user."""
        n = int(np.ceil(2 * cfg.grid_radius_m / cfg.grid_resolution_m))
        half = n * cfg.grid_resolution_m / 2.0
        return cls(cfg.grid_resolution_m, (-half, -half), (n, n))

    def cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat cell index of each ``(N, 2)`` point and whether it falls inside the grid (the
        index of a point outside is meaningless)."""
        return self.cells_of(xy[:, 0], xy[:, 1])

    def cells_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`cells` of the points' ``x`` and ``y`` given apart (contiguous columns are
        read three times faster), in floating point, converted once."""
        col = x - self.origin[0]
        col /= self.resolution
        np.floor(col, out=col)
        row = y - self.origin[1]
        row /= self.resolution
        np.floor(row, out=row)
        inside = (row >= 0) & (row < self.shape[0]) & (col >= 0) & (col < self.shape[1])
        row *= self.shape[1]
        row += col
        row[~inside] = 0
        return row.astype(np.int64), inside

    def centers(self) -> tuple[np.ndarray, np.ndarray]:
        """User-frame x and y of every cell centre, each ``shape``."""
        ys = self.origin[1] + (np.arange(self.shape[0]) + 0.5) * self.resolution
        xs = self.origin[0] + (np.arange(self.shape[1]) + 0.5) * self.resolution
        gx, gy = np.meshgrid(xs, ys)
        return gx, gy


@dataclass
class FloorGrid:
    """The map and the per-cell layers it was derived from (all ``spec.shape``).

    Attributes:
        spec: the cell geometry.
        cells: uint8 character codes (``.``, ``#``, ``!``, ``?``).
        floor: points on the floor plane per cell.
        obstacle: points between the obstacle height and ``z_max`` per cell.
        below: points under the floor per cell (a step down, a stairwell, a kerb).
        low: points just above the floor, under the obstacle height, per cell.
    """

    spec: GridSpec
    cells: np.ndarray
    floor: np.ndarray
    obstacle: np.ndarray
    below: np.ndarray
    low: np.ndarray

    def rows(self) -> tuple[list[str], tuple[float, float]]:
        """The map cropped to the cells that are not unknown: the rows and their origin."""
        known = self.cells != UNKNOWN
        if not known.any():
            return [], self.spec.origin
        r = np.flatnonzero(known.any(axis=1))
        c = np.flatnonzero(known.any(axis=0))
        sub = self.cells[r[0]:r[-1] + 1, c[0]:c[-1] + 1]
        res = self.spec.resolution
        origin = (self.spec.origin[0] + c[0] * res, self.spec.origin[1] + r[0] * res)
        return [row.tobytes().decode("ascii") for row in sub], origin


LAYERS = ("floor", "obstacle", "below", "low")
"""The height bands counted per cell, in the order of :func:`layer_counts`."""


def _bands(h: np.ndarray, cfg: AnalysisConfig) -> list[tuple[int, np.ndarray]]:
    """The points of each height band: ``(layer, mask)`` pairs (the layer's index in
    :data:`LAYERS`), or, when the bands do not overlap (the usual heights: the floor tolerance
    under the obstacle height under ``z_max``), one ``(-1, code)`` pair found in one pass:
    each point's band as 0 below, 1 floor, 2 low, 3 obstacle, 4 above ``z_max``."""
    tol, low_top, top = cfg.floor_tolerance_m, cfg.obstacle_min_height_m, cfg.z_max_m
    if tol <= low_top <= top:
        code = (h >= -tol).view(np.int8).copy()
        code += (h > tol).view(np.int8)
        code += (h > low_top).view(np.int8)
        code += (h > top).view(np.int8)
        return [(-1, code)]
    return [(0, np.abs(h) <= tol), (1, (h > low_top) & (h <= top)), (2, h < -tol),
            (3, (h > tol) & (h <= low_top))]


BAND_LAYER = (2, 0, 3, 1)
"""The layer of :data:`LAYERS` of each band code 0-3 of :func:`_bands` (below, floor, low,
obstacle)."""


def _masks(h: np.ndarray, cfg: AnalysisConfig) -> list[tuple[int, np.ndarray]]:
    """The points of each layer of :data:`LAYERS`: ``(layer, mask)`` pairs."""
    bands = _bands(h, cfg)
    if bands[0][0] >= 0:
        return bands
    code = bands[0][1]
    return [(layer, code == band) for band, layer in enumerate(BAND_LAYER)]


def layer_counts(user_points: np.ndarray, spec: GridSpec, cfg: AnalysisConfig,
                 cells: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, int]:
    """Points per cell of each layer of :data:`LAYERS`, ``(4, rows, columns)``, counted in one
    ``bincount``, and how many points fell inside the grid.

    ``cells``: the points' ``spec.cells`` when already known (not computed again)."""
    size = spec.shape[0] * spec.shape[1]
    x, y, h = np.ascontiguousarray(user_points.T)
    flat, inside = spec.cells_of(x, y) if cells is None else cells
    bands = _bands(h, cfg)
    if bands[0][0] < 0:
        code = bands[0][1]
        code[~inside] = 4       # a fresh array: the shared ``inside`` is not changed
        key = code.astype(np.int64)
        key *= size
        key += flat
        counts = np.bincount(key, minlength=5 * size)[:4 * size].reshape(4, *spec.shape)
        counts = counts[list(np.argsort(BAND_LAYER))]
    else:
        key = np.concatenate([flat[mask & inside] + layer * size for layer, mask in bands])
        counts = np.bincount(key, minlength=4 * size).reshape(4, *spec.shape)
    return counts, int(np.count_nonzero(inside))


def project(user_points: np.ndarray, cfg: AnalysisConfig,
            cells: tuple[np.ndarray, np.ndarray] | None = None) -> FloorGrid:
    """Project user-frame points to the floor map.

    Args:
        user_points: ``(N, 3)`` points in the user frame (z above the floor).
        cfg: heights and cell size.
        cells: the points' cells in ``GridSpec.around_user(cfg)`` (``spec.cells``) when the
            caller has them already.

    Returns:
        The :class:`FloorGrid`.
    """
    spec = GridSpec.around_user(cfg)
    counts, _ = layer_counts(user_points, spec, cfg, cells)
    floor, obstacle, below, low = (np.ascontiguousarray(c) for c in counts)
    chars = np.full(spec.shape, UNKNOWN, dtype=np.uint8)
    chars[floor > 0] = WALKABLE
    chars[obstacle >= cfg.min_obstacle_points] = OBSTACLE
    return FloorGrid(spec, chars, floor, obstacle, below, low)


def add_points(grid: FloorGrid, user_points: np.ndarray, cfg: AnalysisConfig) -> int:
    """Count more user-frame points into a map, in place, with work in proportion to them.

    The layers gain the points' counts (the same height bands as :func:`project`) and the
    cells they touch are derived again; a hazard cell ``!`` stays one. The map a scan's points
    make when added block by block equals :func:`project` of them all.

    Returns:
        How many of the points fell inside the grid.
    """
    flat, inside = grid.spec.cells(user_points[:, :2])
    flat, h = flat[inside], user_points[inside, 2]
    layers = (grid.floor, grid.obstacle, grid.below, grid.low)
    for layer, mask in _masks(h, cfg):
        np.add.at(layers[layer].reshape(-1), flat[mask], 1)
    touched = np.unique(flat)
    cells = grid.cells.reshape(-1)
    keep = cells[touched] == HAZARD
    fresh = np.where(grid.obstacle.reshape(-1)[touched] >= cfg.min_obstacle_points, OBSTACLE,
                     np.where(grid.floor.reshape(-1)[touched] > 0, WALKABLE, UNKNOWN))
    cells[touched] = np.where(keep, HAZARD, fresh).astype(np.uint8)
    return int(len(flat))
