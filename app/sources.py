"""Where a scan comes from: a scene (simulated), a cloud file, or the scanner.

Every front end turns its SOURCE argument into a :class:`Scan` here, so live, simulated and
recorded scans enter the analysis at the same place.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.cloud_io import FORMATS, read_cloud
from app.config import ROOT, Config
from app.errors import InputError

SCENE_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class Scan:
    """One scan: sensor-frame ``points``, optional ``labels``, the model's ``source`` entry and
    how long it took to get (``load_ms``)."""

    points: np.ndarray
    labels: np.ndarray | None
    source: dict
    load_ms: float


def resolve_path(name: str) -> Path:
    """A path as given, or relative to the project root when it is not found as given."""
    p = Path(name)
    if not p.exists() and not p.is_absolute() and (ROOT / p).exists():
        return ROOT / p
    return p


def source_kind(source: str) -> str:
    """``scanner``, ``scene`` or ``file`` for a SOURCE argument (InputError otherwise)."""
    if source == "scanner":
        return "scanner"
    suffix = Path(source).suffix.lower()
    if suffix in SCENE_SUFFIXES:
        return "scene"
    if suffix in FORMATS:
        return "file"
    raise InputError(f"{source}: not a source; expected a scene file (.yaml), a cloud file ("
                     + ", ".join(FORMATS) + ") or the word scanner")


def default_source(config: Config) -> str:
    """The configured default scene."""
    return str(resolve_path(config.sources.default_scene))


def acquire(source: str, config: Config, seed: int | None = None,
            progress: Callable[[float], None] | None = None) -> Scan:
    """Take one scan from ``source``.

    Args:
        source: a scene file, a cloud file or ``scanner``.
        config: the configuration (scanner geometry, ports).
        seed: the simulated noise's seed (default: ``analysis.seed``).
        progress: called with 0.25, 0.5 and 0.75 during a live sweep.

    Raises:
        InputError: a bad source or file; DeviceError: the scanner did not answer.
    """
    kind = source_kind(source)
    t0 = time.perf_counter()
    if kind == "scene":
        from app.sim.simulator import Simulator

        path = resolve_path(source)
        sim = Simulator.from_scene_file(path, config)
        cloud = sim.scan(seed=config.analysis.seed if seed is None else seed)
        return Scan(cloud.points, cloud.labels, {"kind": "scene", "name": sim.scene.name},
                    (time.perf_counter() - t0) * 1000.0)
    if kind == "file":
        path = resolve_path(source)
        points = read_cloud(path)
        return Scan(points, None, {"kind": "file", "name": path.name},
                    (time.perf_counter() - t0) * 1000.0)
    from app.hardware.sweep import sweep_once  # the hardware path, imported only when used
    from app.scan.lines import assemble

    if not config.sources.laser_port or not config.sources.servo_port:
        raise InputError("scanner: no ports configured; expected sources.laser_port and "
                         "sources.servo_port in the configuration (see guidedog devices)")
    cloud = assemble(sweep_once(config, progress=progress), config.scanner)
    return Scan(cloud.points, None, {"kind": "scanner", "name": config.sources.laser_port},
                (time.perf_counter() - t0) * 1000.0)
