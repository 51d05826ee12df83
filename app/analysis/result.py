"""What one analysis found, and the shape of a detector that adds to it.

Kept apart from the pipeline so that the detectors of scene understanding, which sit above the
engine, import this and nothing of the pipeline: the engine runs detectors it is given.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.analysis.floor import Floor, UserFrame
from app.analysis.grid import FloorGrid
from app.analysis.planes import Plane
from app.analysis.walls import WallSegment
from app.config import AnalysisConfig


@dataclass
class Analysis:
    """Everything one analysis found: the scene model and the arrays behind it.

    The detectors of scene understanding read the arrays (the downsampled cloud in the user
    frame, the plane each point belongs to, the floor map's layers) and add to ``model``.

    ``full_cells`` and :attr:`cells` are the map cells of ``full_user_points`` and of
    ``user_points``, computed once (by the pipeline; the centroids' on first use), exactly
    what ``grid.spec.cells(pts[:, :2])`` gives for them: ``(flat, inside)``, the flat cell
    index of each point (0 when outside the map) and whether it lies inside; the cells of a
    subset ``sub`` of the points are ``flat[sub], inside[sub]``. Read-only: copy before
    changing them.
    """

    model: dict[str, Any]
    points: np.ndarray
    planes: list[Plane]
    roles: list[str]
    floor: Floor | None
    frame: UserFrame | None
    user_points: np.ndarray | None = None
    plane_of: np.ndarray | None = None
    grid: FloorGrid | None = None
    walls: list[WallSegment] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    full_user_points: np.ndarray | None = None
    context: dict[str, Any] = field(default_factory=dict)
    full_cells: tuple[np.ndarray, np.ndarray] | None = None
    _cells: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def cells(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The map cells of ``user_points`` (see above), computed on first use; None without
        a map."""
        if self._cells is None and self.grid is not None and self.user_points is not None:
            up = self.user_points
            self._cells = self.grid.spec.cells_of(up[:, 0], up[:, 1])
        return self._cells


Detector = Callable[[Analysis, AnalysisConfig], None]
