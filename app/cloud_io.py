"""Cloud files: PLY, PCD (PCL's binary_compressed too), XYZ and NPY, in the sensor frame.

:func:`read_cloud` drops NaNs and infinities and flattens organised clouds; an empty, truncated,
non-numeric or absurdly large file raises :class:`~app.errors.CloudError` with one line.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from app.errors import CloudError

FORMATS = (".ply", ".pcd", ".xyz", ".npy")
MAX_BYTES = 4 * 1024**3          # a cloud file larger than this is refused
MAX_POINTS = 60_000_000          # and so is one with more points than this
MAX_COORDINATE = 1.0e4           # metres: anything farther is not a range-scanner return


def _fmt(path: Path) -> str:
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise CloudError(f"{path}: unknown cloud format {ext or '(no extension)'!r}; expected "
                         "one of " + ", ".join(FORMATS))
    return ext


def read_cloud(path: str | Path) -> np.ndarray:
    """Read a cloud file into ``(N, 3)`` float64 points, NaNs and infinities dropped.

    Raises:
        CloudError: the file is missing, of an unknown format, empty, truncated, non-numeric,
            or absurdly large.
    """
    p = Path(path)
    ext = _fmt(p)
    try:
        size = p.stat().st_size
    except FileNotFoundError:
        raise CloudError(f"{p}: no such cloud file") from None
    except OSError as exc:
        raise CloudError(f"{p}: cannot read it ({exc.strerror})") from None
    if not p.is_file():
        raise CloudError(f"{p}: not a file; expected a cloud file")
    if size == 0:
        raise CloudError(f"{p}: the file is empty; expected points")
    if size > MAX_BYTES:
        raise CloudError(f"{p}: {size / 1024**3:.1f} GiB is too large; expected at most "
                         f"{MAX_BYTES // 1024**3} GiB")
    if ext == ".npy":
        pts = _read_npy(p)
    elif ext == ".xyz":
        pts = _read_xyz(p)
    else:
        pts = _read_open3d(p)
    _check_count(p, pts.shape[0])
    pts = pts[np.isfinite(pts).all(axis=1)]
    if pts.shape[0] == 0:
        raise CloudError(f"{p}: no valid points (all empty, NaN or infinite); expected x y z "
                         "values")
    if np.abs(pts).max() > MAX_COORDINATE:
        raise CloudError(f"{p}: coordinates up to {np.abs(pts).max():.3g}; expected metres "
                         f"within {MAX_COORDINATE:g} of the scanner")
    return np.ascontiguousarray(pts, dtype=np.float64)


def _read_npy(p: Path) -> np.ndarray:
    try:
        arr = np.load(p, allow_pickle=False, mmap_mode="r")
    except (ValueError, OSError, EOFError) as exc:
        raise CloudError(f"{p}: not a readable .npy array ({exc}); expected an N x 3 float "
                         "array") from None
    if arr.dtype.kind not in "fiu" or arr.ndim < 2 or arr.shape[-1] < 3:
        raise CloudError(f"{p}: array of shape {arr.shape} and type {arr.dtype}; expected an "
                         "N x 3 numeric array")
    _check_count(p, int(np.prod(arr.shape[:-1])))
    try:
        return np.asarray(arr[..., :3], dtype=np.float64).reshape(-1, 3)
    except (ValueError, OSError) as exc:
        raise CloudError(f"{p}: truncated .npy data ({exc})") from None


def _read_xyz(p: Path) -> np.ndarray:
    rows = []
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        for number, line in enumerate(fh, 1):
            text = line.split("#", 1)[0].strip()
            if not text:
                continue
            parts = text.replace(",", " ").split()
            if len(parts) < 3:
                raise CloudError(f"{p}: line {number}: {len(parts)} values; expected x y z")
            try:
                rows.append((float(parts[0]), float(parts[1]), float(parts[2])))
            except ValueError:
                raise CloudError(f"{p}: line {number}: {text[:40]!r} is not numeric; expected "
                                 "x y z numbers") from None
            if len(rows) > MAX_POINTS:
                raise CloudError(f"{p}: more than {MAX_POINTS:,} points; too many")
    if not rows:
        raise CloudError(f"{p}: no points; expected lines of x y z")
    return np.array(rows, dtype=np.float64)


def _pcd_header(p: Path) -> dict[str, str]:
    header: dict[str, str] = {}
    with p.open("rb") as fh:
        for _ in range(30):
            line = fh.readline()
            if not line:
                break
            text = line.decode("ascii", errors="replace").strip()
            if not text or text.startswith("#"):
                continue
            key, _, value = text.partition(" ")
            header[key.upper()] = value.strip()
            if key.upper() == "DATA":
                break
    return header


def _check_count(p: Path, n: int) -> None:
    if n > MAX_POINTS:
        raise CloudError(f"{p}: {n:,} points is too many; expected at most {MAX_POINTS:,}")


def _ply_vertices(p: Path) -> int | None:
    with p.open("rb") as fh:
        for _ in range(50):
            line = fh.readline().decode("ascii", errors="replace").split()
            if line[:2] == ["element", "vertex"] and len(line) == 3 and line[2].isdigit():
                return int(line[2])
            if line[:1] == ["end_header"]:
                break
    return None


def _read_open3d(p: Path) -> np.ndarray:
    import open3d as o3d

    if p.suffix.lower() == ".ply":
        n = _ply_vertices(p)
        if n is not None:
            _check_count(p, n)
    if p.suffix.lower() == ".pcd":
        header = _pcd_header(p)
        n = _expected_points(header)
        if n is not None:
            _check_count(p, n)
        fields = header.get("FIELDS", "").split()
        if "DATA" not in header or not {"x", "y", "z"} <= set(fields):
            raise CloudError(f"{p}: not a PCD point cloud with x y z fields; expected a PCD "
                             "header (FIELDS x y z ..., DATA ascii/binary/binary_compressed)")
    with open(p, "rb") as fh:
        magic = fh.read(3)
    if p.suffix.lower() == ".ply" and magic != b"ply":
        raise CloudError(f"{p}: no PLY header; expected a file starting with 'ply'")
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        try:
            cloud = o3d.t.io.read_point_cloud(str(p))
        except RuntimeError as exc:
            raise CloudError(f"{p}: cannot read it ({exc})") from None
    if "positions" not in cloud.point or len(cloud.point.positions) == 0:
        raise CloudError(f"{p}: no points could be read (truncated or damaged?); expected "
                         "x y z data")
    return cloud.point.positions.numpy().astype(np.float64)


def _expected_points(header: dict[str, str]) -> int | None:
    try:
        return int(header.get("POINTS", ""))
    except ValueError:
        return None


def check_writable(path: str | Path) -> None:
    """Raise CloudError unless a file can be written at ``path`` (its folder exists and is
    writable, and it is not a folder itself)."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise CloudError(f"{p}: the folder {folder} does not exist; expected a writable path")
    if p.is_dir() or not os.access(folder, os.W_OK):
        raise CloudError(f"{p}: cannot write there; expected a writable file path")


def check_cloud_path(path: str | Path) -> Path:
    """Check, before any work, that a cloud can be written at ``path``: a known format and a
    writable folder.

    Raises:
        CloudError: an unknown extension, a missing folder or an unwritable place.
    """
    p = Path(path)
    _fmt(p)
    check_writable(p)
    return p


def write_cloud(path: str | Path, points: np.ndarray) -> None:
    """Write ``(N, 3)`` points as PLY (binary), PCD (binary), XYZ or NPY by extension.

    The file is written to a temporary name and renamed, so a failure never leaves a partial
    cloud under the requested name.
    """
    p = Path(path)
    ext = _fmt(p)
    check_writable(p)
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    tmp = p.with_name(f".{p.name}.part{ext}")
    try:
        if ext == ".npy":
            with open(tmp, "wb") as fh:
                np.save(fh, pts.astype(np.float32))
        elif ext == ".xyz":
            np.savetxt(tmp, pts, fmt="%.4f")
        else:
            import open3d as o3d

            cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
            with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
                ok = o3d.io.write_point_cloud(str(tmp), cloud, write_ascii=False)
            if not ok:
                raise CloudError(f"{p}: could not write the cloud")
        os.replace(tmp, p)
    except OSError as exc:
        raise CloudError(f"{p}: cannot write it ({exc.strerror})") from None
    finally:
        if tmp.exists():
            tmp.unlink()
