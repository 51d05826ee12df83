"""Writing a scanned cloud: atomically, so a failed scan never leaves a file behind."""

from __future__ import annotations

import contextlib
import importlib
import os
from pathlib import Path

import numpy as np

from app.errors import InputError

LOCAL_FORMATS = (".npy", ".xyz")
#: What ``app.cloud_io.write_cloud`` writes, when that module is there.
LEAD_FORMATS = (".ply", ".pcd", ".xyz", ".npy")


def _lead_writer() -> object | None:
    try:
        module = importlib.import_module("app.cloud_io")
    except ModuleNotFoundError as exc:
        if exc.name and "app.cloud_io".startswith(exc.name):
            return None
        raise
    return getattr(module, "write_cloud", None)


def check_cloud_path(path: str | Path) -> Path:
    """Check before scanning that ``path`` has a format we can write and a folder that exists.

    Raises:
        InputError: an unknown extension or a missing folder.
    """
    p = Path(path)
    formats = LEAD_FORMATS if _lead_writer() is not None else LOCAL_FORMATS
    if p.suffix.lower() not in formats:
        raise InputError(f"{p}: cannot write a cloud with extension {p.suffix or '(none)'!r}; "
                         f"use one of {', '.join(formats)}")
    if not p.parent.is_dir():
        raise InputError(f"{p}: the folder {p.parent} does not exist")
    return p


def write_points(path: str | Path, points: np.ndarray) -> Path:
    """Write ``(N, 3)`` points to ``path`` (.npy, .xyz, or what ``app.cloud_io`` supports).

    The file is written beside its target and renamed into place, so it is either complete or
    absent.
    """
    p = check_cloud_path(path)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    writer = _lead_writer()
    if writer is not None:
        writer(p, pts)  # type: ignore[operator]  # atomic itself
        return p
    tmp = p.with_name(f".{p.stem}.partial-{os.getpid()}{p.suffix}")
    try:
        if p.suffix.lower() == ".npy":
            with open(tmp, "wb") as fh:
                np.save(fh, pts)
        else:
            np.savetxt(tmp, pts, fmt="%.4f")
        os.replace(tmp, p)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return p
