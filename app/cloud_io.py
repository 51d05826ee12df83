"""Cloud files: PLY, PCD (PCL's binary_compressed too), XYZ and NPY, in the sensor frame.

:func:`read_cloud` drops NaNs and infinities and flattens organised clouds; an empty, truncated,
non-numeric or absurdly large file raises :class:`~app.errors.CloudError` with one line.
"""

from __future__ import annotations

import io
import math
import os
import warnings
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


def _check_npy(p: Path, size: int) -> None:
    """The .npy header read and checked against the file's size before any mapping."""
    try:
        with open(p, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            elif version in ((2, 0), (3, 0)):
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
            else:
                raise ValueError(f"version {version}")
            offset = fh.tell()
    except (ValueError, OSError, EOFError, SyntaxError) as exc:
        raise CloudError(f"{p}: not a readable .npy array ({str(exc)[:80]}); expected an "
                         "N x 3 float array") from None
    if dtype.hasobject or dtype.kind not in "fiu" or len(shape) < 2 or shape[-1] < 3:
        raise CloudError(f"{p}: array of shape {shape} and type {dtype}; expected an N x 3 "
                         "numeric array")
    _check_count(p, math.prod(shape[:-1]))
    expected = offset + math.prod(shape) * dtype.itemsize
    if size != expected:
        raise CloudError(f"{p}: {size:,} bytes but its header ({' x '.join(map(str, shape))} "
                         f"{dtype}) needs {expected:,}; "
                         + ("truncated" if size < expected else "extra data after the array")
                         + "; expected a complete .npy file")


def _read_npy(p: Path) -> np.ndarray:
    _check_npy(p, p.stat().st_size)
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
    """x y z a line (commas allowed, ``#`` comments): counted first, then parsed by numpy in
    blocks; a bad line is found and named by :func:`_xyz_error`."""
    _check_count(p, _data_lines(p, 0, p.stat().st_size))
    blocks = []
    with p.open("rb") as fh:
        while True:
            block = fh.readlines(8 * 1024 * 1024)
            if not block:
                break
            text = b"".join(block).replace(b",", b" ").decode("utf-8", errors="replace")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")         # a block of comments only
                    blocks.append(np.loadtxt(io.StringIO(text), dtype=np.float64,
                                             comments="#", usecols=(0, 1, 2), ndmin=2))
            except (ValueError, IndexError):
                return _xyz_error(p)
    pts = np.concatenate(blocks) if blocks else np.zeros((0, 3))
    if not len(pts):
        raise CloudError(f"{p}: no points; expected lines of x y z")
    return pts


def _xyz_error(p: Path) -> np.ndarray:
    """Read line by line to the first bad line and refuse it (only after numpy failed)."""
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


_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2,
              "int16": 2, "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}
_HEADER_BYTES = 64 * 1024       # a PLY or PCD header longer than this is not a header


def _header_end(p: Path, head: bytes, marker: bytes) -> int:
    """The offset of the data: just after the line that starts with ``marker``."""
    at = 0
    while True:
        nl = head.find(b"\n", at)
        if nl < 0:
            raise CloudError(f"{p}: no complete header (no {marker.decode()} line in its first "
                             f"{_HEADER_BYTES // 1024} KiB); expected a cloud file header")
        if head[at:nl].strip().upper().startswith(marker.upper()):
            return nl + 1
        at = nl + 1


def _data_lines(p: Path, offset: int, size: int) -> int:
    """Lines of text after ``offset``, blank lines at the end not counted (read in chunks)."""
    newlines, tail = 0, b""
    with open(p, "rb") as fh:
        fh.seek(offset)
        while chunk := fh.read(16 * 1024 * 1024):
            newlines += chunk.count(b"\n")
            tail = (tail + chunk)[-65536:]
    lines = newlines + (1 if tail and not tail.endswith(b"\n") else 0)
    content = tail.rstrip()
    after = tail[len(content):]        # the whitespace after the last value
    if after:
        # its first newline ends the last line of data; every other line in it is blank
        lines -= after.count(b"\n") - (1 if content else 0) + \
            (0 if tail.endswith(b"\n") else 1)
    return lines


#: Bytes after a binary cloud's data that are tolerated, as a fraction of the data (some
#: writers pad the file; a real Kinect frame in the reference data carries 0.1 %).
TRAILING_SLACK = 0.01


def _refuse_count(p: Path, what: str, expected: int, found: int, unit: str,
                  slack: int = 0) -> None:
    if not expected <= found <= expected + slack:
        state = "truncated" if found < expected else "longer than its header says"
        raise CloudError(f"{p}: {state}: the header promises {what}, {expected:,} {unit}, "
                         f"the file holds {found:,}; expected a complete cloud file")


def _check_ply(p: Path, size: int) -> tuple[int, list[int]] | None:
    """The PLY header's element counts checked against the file's size (binary) or its
    number of data lines (ASCII), before any point is read.

    Returns:
        For an ASCII file whose first element is the vertex (no list property): the data's
        offset and the columns of x, y and z, to be read by numpy; else None.
    """
    with open(p, "rb") as fh:
        head = fh.read(_HEADER_BYTES)
    if not head.startswith(b"ply"):
        raise CloudError(f"{p}: no PLY header; expected a file starting with 'ply'")
    offset = _header_end(p, head, b"end_header")
    fmt = ""
    elements: list[list] = []         # name, count, row bytes (None: has a list property)
    names: list[str] = []             # the vertex element's properties
    for raw in head[:offset].decode("ascii", errors="replace").splitlines():
        words = raw.split()
        if words[:1] == ["format"] and len(words) >= 2:
            fmt = words[1]
        elif words[:1] == ["element"]:
            if len(words) != 3 or not words[2].isdigit():
                raise CloudError(f"{p}: PLY header line {raw[:40]!r}; expected element NAME "
                                 "COUNT")
            elements.append([words[1], int(words[2]), 0])
        elif words[:1] == ["property"] and elements:
            if words[1:2] == ["list"]:
                elements[-1][2] = None
            elif len(words) == 3 and words[1] in _PLY_SIZES:
                if elements[-1][2] is not None:
                    elements[-1][2] += _PLY_SIZES[words[1]]
                if elements[-1][0] == "vertex":
                    names.append(words[2])
            else:
                raise CloudError(f"{p}: PLY header line {raw[:40]!r}; expected property TYPE "
                                 "NAME")
    vertex = next((e for e in elements if e[0] == "vertex"), None)
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian") or vertex is None:
        raise CloudError(f"{p}: a PLY header without a format or a vertex element; expected "
                         "format ascii/binary_little_endian/binary_big_endian and element "
                         "vertex N")
    if not {"x", "y", "z"} <= set(names):
        raise CloudError(f"{p}: its vertices have no x, y and z properties; expected a point "
                         "cloud")
    _check_count(p, vertex[1])
    if fmt == "ascii":
        _refuse_count(p, f"{vertex[1]:,} vertices", sum(e[1] for e in elements),
                      _data_lines(p, offset, size), "lines")
        if elements[0] is vertex and vertex[2] is not None:
            return offset, [names.index(a) for a in "xyz"]
        return None
    need, exact = 0, True
    for _, count, row in elements:
        if row is None:           # a list property (faces): its size is not in the header
            exact = False
            break
        need += count * row
    found = size - offset
    if found < need or (exact and found > need + int(need * TRAILING_SLACK)):
        _refuse_count(p, f"{vertex[1]:,} vertices", need, found, "bytes of data",
                      int(need * TRAILING_SLACK))
    return None


def _check_pcd(p: Path, size: int, header: dict[str, str]) -> tuple[int, list[int]] | None:
    """The PCD header's POINTS checked against WIDTH x HEIGHT and the data's size (binary,
    binary_compressed) or line count (ascii).

    Returns:
        For ASCII data: its offset and the columns of x, y and z (numpy reads it); else None.
    """
    fields = header.get("FIELDS", "").split()
    if "DATA" not in header or not {"x", "y", "z"} <= set(fields):
        raise CloudError(f"{p}: not a PCD point cloud with x y z fields; expected a PCD "
                         "header (FIELDS x y z ..., DATA ascii/binary/binary_compressed)")
    try:
        n = int(header.get("POINTS", ""))
        sizes = [int(v) for v in header.get("SIZE", "").split()]
        counts = [int(v) for v in header.get("COUNT", "1 " * len(fields)).split()]
        width, height = int(header.get("WIDTH", n)), int(header.get("HEIGHT", 1))
    except ValueError:
        raise CloudError(f"{p}: PCD header with a POINTS, SIZE, COUNT, WIDTH or HEIGHT that "
                         "is not whole numbers; expected a valid PCD header") from None
    if n < 0 or len(sizes) != len(fields) or len(counts) != len(fields) or \
            width * height != n or any(v not in (1, 2, 4, 8) for v in sizes) or \
            any(c < 1 for c in counts):
        raise CloudError(f"{p}: PCD header whose FIELDS, SIZE, COUNT, WIDTH x HEIGHT and "
                         "POINTS do not agree; expected a valid PCD header")
    _check_count(p, n)
    with open(p, "rb") as fh:
        head = fh.read(_HEADER_BYTES)
    offset = _header_end(p, head, b"DATA")
    kind = header["DATA"].split()[0].lower() if header["DATA"].split() else ""
    row = sum(s * c for s, c in zip(sizes, counts, strict=True))
    if kind == "ascii":
        _refuse_count(p, f"{n:,} points", n, _data_lines(p, offset, size), "lines")
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        return offset, [int(starts[fields.index(a)]) for a in "xyz"]
    if kind == "binary":
        _refuse_count(p, f"{n:,} points", n * row, size - offset, "bytes of data",
                      int(n * row * TRAILING_SLACK))
    elif kind == "binary_compressed":
        with open(p, "rb") as fh:
            fh.seek(offset)
            sizes_raw = fh.read(8)
        if len(sizes_raw) < 8:
            raise CloudError(f"{p}: truncated: no compressed data after the header")
        packed, unpacked = np.frombuffer(sizes_raw, dtype="<u4")
        if int(unpacked) != n * row:
            raise CloudError(f"{p}: its compressed data unpacks to {int(unpacked):,} bytes, "
                             f"but {n:,} points need {n * row:,}; expected a valid PCD file")
        if int(packed) + 8 > size - offset:
            raise CloudError(f"{p}: truncated: {size - offset - 8:,} bytes of compressed "
                             f"data, the file says {int(packed):,}")
    else:
        raise CloudError(f"{p}: DATA {header['DATA'][:20]!r}; expected ascii, binary or "
                         "binary_compressed")
    return None


def _read_ascii(p: Path, offset: int, columns: list[int]) -> np.ndarray:
    """ASCII data read by numpy: a value that is not a number is refused with its line."""
    with open(p, "rb") as fh:
        fh.seek(offset)
        try:
            return np.loadtxt(fh, dtype=np.float64, usecols=columns, ndmin=2)
        except (ValueError, IndexError) as exc:
            raise CloudError(f"{p}: its data is not numbers x y z ({str(exc)[:80]}); expected "
                             "one point a line") from None


def _read_open3d(p: Path) -> np.ndarray:
    import open3d as o3d

    size = p.stat().st_size
    if p.suffix.lower() == ".ply":
        ascii_data = _check_ply(p, size)
    else:
        ascii_data = _check_pcd(p, size, _pcd_header(p))
    if ascii_data is not None:
        return _read_ascii(p, *ascii_data)
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        try:
            cloud = o3d.t.io.read_point_cloud(str(p))
        except RuntimeError as exc:
            raise CloudError(f"{p}: cannot read it ({exc})") from None
    if "positions" not in cloud.point or len(cloud.point.positions) == 0:
        raise CloudError(f"{p}: no points could be read (truncated or damaged?); expected "
                         "x y z data")
    return cloud.point.positions.numpy().astype(np.float64)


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
