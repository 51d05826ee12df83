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
        """Flat cell index of each ``(N, 2)`` point and whether it falls inside the grid."""
        col = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        inside = (row >= 0) & (row < self.shape[0]) & (col >= 0) & (col < self.shape[1])
        return row * self.shape[1] + col, inside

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


def project(user_points: np.ndarray, cfg: AnalysisConfig) -> FloorGrid:
    """Project user-frame points to the floor map.

    Args:
        user_points: ``(N, 3)`` points in the user frame (z above the floor).
        cfg: heights and cell size.

    Returns:
        The :class:`FloorGrid`.
    """
    spec = GridSpec.around_user(cfg)
    flat, inside = spec.cells(user_points[:, :2])
    h = user_points[:, 2]
    size = spec.shape[0] * spec.shape[1]

    def count(mask: np.ndarray) -> np.ndarray:
        sel = mask & inside
        return np.bincount(flat[sel], minlength=size).reshape(spec.shape)

    tol = cfg.floor_tolerance_m
    floor = count(np.abs(h) <= tol)
    obstacle = count((h > cfg.obstacle_min_height_m) & (h <= cfg.z_max_m))
    below = count(h < -tol)
    low = count((h > tol) & (h <= cfg.obstacle_min_height_m))
    cells = np.full(spec.shape, UNKNOWN, dtype=np.uint8)
    cells[floor > 0] = WALKABLE
    cells[obstacle >= cfg.min_obstacle_points] = OBSTACLE
    return FloorGrid(spec, cells, floor, obstacle, below, low)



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
    tol = cfg.floor_tolerance_m
    for layer, mask in ((grid.floor, np.abs(h) <= tol),
                        (grid.obstacle, (h > cfg.obstacle_min_height_m) & (h <= cfg.z_max_m)),
                        (grid.below, h < -tol),
                        (grid.low, (h > tol) & (h <= cfg.obstacle_min_height_m))):
        np.add.at(layer.reshape(-1), flat[mask], 1)
    touched = np.unique(flat)
    cells = grid.cells.reshape(-1)
    keep = cells[touched] == HAZARD
    fresh = np.where(grid.obstacle.reshape(-1)[touched] >= cfg.min_obstacle_points, OBSTACLE,
                     np.where(grid.floor.reshape(-1)[touched] > 0, WALKABLE, UNKNOWN))
    cells[touched] = np.where(keep, HAZARD, fresh).astype(np.uint8)
    return int(len(flat))
