"""The scene model's floor map (``model["grid"]``) as arrays, with clearance and cell classes.

Pure logic (numpy only). Row 0 of the map is the lowest y, column 0 the lowest x; cell
``(r, c)`` has its centre at ``(x0 + (c + 0.5) * res, y0 + (r + 0.5) * res)`` in the user frame.
Cells outside the map count as unknown ``?``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

WALKABLE, OBSTACLE, HAZARD, UNKNOWN = ord("."), ord("#"), ord("!"), ord("?")

GAP_CELLS = 2
"""An unknown cell with seen floor on both sides within this many cells (along a row, a
column or a diagonal) is a sampling gap of the scan, not unseen space: the scan's lines thin
out with distance and leave such holes in open floor."""

SHADOW_COS = 0.5
"""An unknown cell is behind an obstacle cell when the way from the obstacle to it is within
60 degrees of the scanner's line of sight through the obstacle; an unknown cell beside or
in front of a thing (a sampling hole along a wall's face, seen edge-on) is no part of it."""


@dataclass(frozen=True)
class FloorMap:
    """The floor map as a ``uint8`` array of character codes.

    Attributes:
        cells: ``(rows, cols)`` character codes (``.``, ``#``, ``!``, ``?``).
        resolution: metres per cell.
        origin: user-frame ``(x, y)`` of the lower-left corner of cell ``(0, 0)``.
    """

    cells: np.ndarray
    resolution: float
    origin: tuple[float, float]

    @classmethod
    def from_model(cls, model: Mapping[str, Any]) -> FloorMap | None:
        """The map of a scene model, or None when it has none (no floor found)."""
        grid = model.get("grid")
        if not grid or not grid.get("rows"):
            return None
        return cls.from_rows(grid["rows"], float(grid["resolution"]),
                             (float(grid["origin"][0]), float(grid["origin"][1])))

    @classmethod
    def from_rows(cls, rows: list[str], resolution: float,
                  origin: tuple[float, float]) -> FloorMap:
        """A map from its rows of characters (row 0 the lowest y)."""
        width = max(len(r) for r in rows)
        text = "".join(r.ljust(width, "?") for r in rows).encode("ascii")
        cells = np.frombuffer(text, dtype=np.uint8).reshape(len(rows), width).copy()
        return cls(cells, resolution, origin)

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (int(self.cells.shape[0]), int(self.cells.shape[1]))

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """User-frame x and y of every cell centre, each of :attr:`shape`."""
        xs = self.origin[0] + (np.arange(self.shape[1]) + 0.5) * self.resolution
        ys = self.origin[1] + (np.arange(self.shape[0]) + 0.5) * self.resolution
        gx, gy = np.meshgrid(xs, ys)
        return gx, gy

    def cell_of(self, xy: np.ndarray | tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        """Row and column indices of points (may fall outside the map)."""
        p = np.asarray(xy, dtype=np.float64)
        col = np.floor((p[..., 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((p[..., 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return row, col

    def centre_of(self, row: int, col: int) -> tuple[float, float]:
        """User-frame centre of one cell."""
        return (self.origin[0] + (col + 0.5) * self.resolution,
                self.origin[1] + (row + 0.5) * self.resolution)

    def inside(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """Whether cell indices lie on the map."""
        return (row >= 0) & (row < self.shape[0]) & (col >= 0) & (col < self.shape[1])

    def lookup(self, xy: np.ndarray) -> np.ndarray:
        """The character code under each point; ``?`` off the map."""
        row, col = self.cell_of(xy)
        ok = self.inside(row, col)
        out = np.full(row.shape, UNKNOWN, dtype=np.uint8)
        out[ok] = self.cells[row[ok], col[ok]]
        return out

    def points_of(self, code: int) -> np.ndarray:
        """``(N, 2)`` user-frame centres of every cell with this code."""
        rows, cols = np.nonzero(self.cells == code)
        return np.stack([self.origin[0] + (cols + 0.5) * self.resolution,
                         self.origin[1] + (rows + 0.5) * self.resolution], axis=1)


def _shift(a: np.ndarray, dr: int, dc: int, fill: float | bool) -> np.ndarray:
    """``a`` moved by ``(dr, dc)`` cells: ``out[r, c] = a[r - dr, c - dc]``, ``fill`` outside."""
    out = np.full_like(a, fill)
    rows, cols = a.shape
    rs, rd = (slice(0, rows - dr), slice(dr, rows)) if dr >= 0 else (slice(-dr, rows),
                                                                     slice(0, rows + dr))
    cs, cd = (slice(0, cols - dc), slice(dc, cols)) if dc >= 0 else (slice(-dc, cols),
                                                                     slice(0, cols + dc))
    out[rd, cd] = a[rs, cs]
    return out


def distance_to(mask: np.ndarray, resolution: float, max_m: float) -> np.ndarray:
    """Euclidean distance, in metres, from each cell centre to the nearest ``mask`` cell centre.

    Exact up to ``max_m`` (the minimum over every cell offset within that radius, one numpy
    operation each); ``inf`` beyond it. ``mask`` cells themselves are at 0.

    Args:
        mask: ``(rows, cols)`` booleans.
        resolution: metres per cell.
        max_m: the largest distance worth knowing.

    Returns:
        ``(rows, cols)`` float64 metres.
    """
    reach = int(math.ceil(max_m / resolution))
    out = np.where(mask, 0.0, np.inf)
    if not mask.any():
        return out
    for dr in range(-reach, reach + 1):
        for dc in range(-reach, reach + 1):
            d = math.hypot(dr, dc) * resolution
            if d == 0 or d > max_m:
                continue
            moved = _shift(mask, dr, dc, False)
            np.minimum(out, np.where(moved, d, np.inf), out=out)
    return out


def behind(mask: np.ndarray, gx: np.ndarray, gy: np.ndarray, resolution: float,
           reach_m: float) -> np.ndarray:
    """Cells within ``reach_m`` of a ``mask`` cell and behind it as seen from the scan's origin
    (the way from the mask cell to the cell within 60 degrees of the line of sight).

    Args:
        mask: ``(rows, cols)`` booleans (the obstacle cells).
        gx: user-frame x of every cell centre.
        gy: user-frame y of every cell centre.
        resolution: metres per cell.
        reach_m: how far behind.

    Returns:
        ``(rows, cols)`` booleans (the mask cells themselves not included).
    """
    out = np.zeros(mask.shape, dtype=bool)
    if not mask.any():
        return out
    rng = np.maximum(np.hypot(gx, gy), 1e-9)
    ux, uy = gx / rng, gy / rng
    reach = int(math.ceil(reach_m / resolution))
    for dr in range(-reach, reach + 1):
        for dc in range(-reach, reach + 1):
            d = math.hypot(dr, dc) * resolution
            if d == 0 or d > reach_m:
                continue
            # the line of sight at the cell stands for the one at the obstacle (a cell or two
            # away): the offset from the obstacle to the cell must run along it
            along = (dc * resolution * ux + dr * resolution * uy) >= SHADOW_COS * d
            out |= _shift(mask, dr, dc, False) & along
    return out & ~mask


def sampling_gaps(cells: np.ndarray, gap: int = GAP_CELLS) -> np.ndarray:
    """Unknown cells that are holes in seen floor (see :data:`GAP_CELLS`).

    Args:
        cells: the map's character codes.
        gap: how many cells to look on each side.

    Returns:
        ``(rows, cols)`` booleans, true for an unknown cell bridged by floor on both sides.
    """
    floor = cells == WALKABLE
    bridged = np.zeros(cells.shape, dtype=bool)
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        before = np.zeros_like(bridged)
        after = np.zeros_like(bridged)
        for k in range(1, gap + 1):
            before |= _shift(floor, k * dr, k * dc, False)
            after |= _shift(floor, -k * dr, -k * dc, False)
        bridged |= before & after
    return bridged & (cells == UNKNOWN)
