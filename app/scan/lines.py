"""Scan lines and the one assembly step that turns them into the sensor-frame cloud.

Every source produces the same thing (``scanner.md``): lines of ``beams`` ranges, each beam with
the servo angle at its own time. The simulator, the device emulators and the real drivers all
hand :class:`ScanLines` to :func:`assemble`, so the geometry lives in one place.

A scan is a stream: :func:`assemble` works on any block of lines, so a partial sweep can be
assembled and analysed before the sweep ends, and :func:`concat` joins blocks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.config import ScannerConfig


@dataclass(frozen=True)
class ScanLines:
    """A block of consecutive scan lines.

    Attributes:
        stamp_ms: ``(L,)`` time of step 0 of each line, milliseconds.
        ranges_m: ``(L, B)`` range of each beam, metres; 0 or NaN is no return.
        phi_deg: ``(L, B)`` servo angle at each beam's own time, degrees from the forward
            position (``servo_start_position``; a sweep with a lead-in starts at
            ``-lead_in_deg``), before calibration (sign and zero are applied by
            :func:`assemble`).
        labels: ``(L, B)`` what each beam hit (simulator ground truth), or None.
    """

    stamp_ms: np.ndarray
    ranges_m: np.ndarray
    phi_deg: np.ndarray
    labels: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.ranges_m.ndim != 2 or self.phi_deg.shape != self.ranges_m.shape:
            raise ValueError("ranges_m and phi_deg must both be (lines, beams), got "
                             f"{self.ranges_m.shape} and {self.phi_deg.shape}")
        if self.stamp_ms.shape != (self.ranges_m.shape[0],):
            raise ValueError(f"stamp_ms must be ({self.ranges_m.shape[0]},), "
                             f"got {self.stamp_ms.shape}")
        if self.labels is not None and self.labels.shape != self.ranges_m.shape:
            raise ValueError("labels must match ranges_m")

    def __len__(self) -> int:
        return int(self.ranges_m.shape[0])


@dataclass(frozen=True)
class Cloud:
    """A sensor-frame point cloud.

    Attributes:
        points: ``(N, 3)`` float64 metres, sensor frame.
        labels: ``(N,)`` what each point hit (a string per point), or None.
        line: ``(N,)`` index of the scan line each point came from, or None (a cloud file).
    """

    points: np.ndarray
    labels: np.ndarray | None = None
    line: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.points.shape[0])


def beam_angles_deg(geom: ScannerConfig) -> np.ndarray:
    """Angle of each beam in the scan plane from straight up: ``(B,)`` degrees (beta)."""
    return (np.arange(geom.beams) - geom.front_step) * geom.step_deg


def beam_times_ms(stamp_ms: np.ndarray, geom: ScannerConfig) -> np.ndarray:
    """Time of every beam, ``(L, B)`` milliseconds, from the line stamps ``(L,)``."""
    step_ms = np.arange(geom.beams) * (geom.step_time_us / 1000.0)
    return np.asarray(stamp_ms, dtype=np.float64)[:, None] + step_ms[None, :]


def interpolate_phi(beam_t_ms: np.ndarray, read_t_ms: np.ndarray,
                    read_position: np.ndarray, geom: ScannerConfig) -> np.ndarray:
    """Servo angle at each beam's time from timed servo position reads.

    Args:
        beam_t_ms: times of the beams, any shape, milliseconds.
        read_t_ms: ``(K,)`` increasing times of the position reads, milliseconds.
        read_position: ``(K,)`` servo positions read then (0..4095 units).
        geom: the scanner settings (start position, degrees per unit).

    Returns:
        Degrees from the sweep's start position, the shape of ``beam_t_ms`` (linear between
        reads, held constant beyond the first and last read).
    """
    deg = (np.asarray(read_position, dtype=np.float64) - geom.servo_start_position) \
        * geom.servo_deg_per_unit
    return np.interp(beam_t_ms, np.asarray(read_t_ms, dtype=np.float64), deg)


def _rotation_xy(tilt_deg: tuple[float, float]) -> np.ndarray:
    ax, ay = np.deg2rad(tilt_deg)
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    return ry @ rx


def azimuth_deg(phi_deg: np.ndarray, geom: ScannerConfig) -> np.ndarray:
    """The sensor-frame azimuth of the scan plane for raw servo angles (sign and zero applied),
    degrees from +x (forward); the axis tilt aside. A beam with beta < 0 lies at azimuth + 180.
    """
    return geom.phi_sign * np.asarray(phi_deg, dtype=np.float64) + geom.servo_zero_deg


def beam_rays(phi_deg: np.ndarray, geom: ScannerConfig) -> tuple[np.ndarray, np.ndarray]:
    """Origin and unit direction of every beam in the sensor frame.

    The paper's Eq. 1 with the elevation ``theta = 90 - beta``; calibration (phi sign and
    zero, the optical centre's offset from the axis, the axis tilt) applied.

    Args:
        phi_deg: ``(L, B)`` raw servo angles (see :class:`ScanLines`).
        geom: the scanner settings.

    Returns:
        ``(origins, directions)``, each ``(L, B, 3)`` float64.
    """
    phi = np.deg2rad(azimuth_deg(phi_deg, geom))
    theta = np.deg2rad(90.0 - beam_angles_deg(geom))[None, :]
    cos_t = np.cos(theta)
    cos_p, sin_p = np.cos(phi), np.sin(phi)
    directions = np.stack(np.broadcast_arrays(cos_t * cos_p, cos_t * sin_p, np.sin(theta)),
                          axis=-1)
    radial, along = geom.optical_offset_m
    origins = np.stack(np.broadcast_arrays(radial * cos_p, radial * sin_p,
                                           np.full_like(cos_p, along)), axis=-1)
    if any(geom.axis_tilt_deg):
        rot = _rotation_xy(geom.axis_tilt_deg)
        directions = directions @ rot.T
        origins = origins @ rot.T
    return origins, directions


def valid_returns(ranges_m: np.ndarray, geom: ScannerConfig) -> np.ndarray:
    """Mask of the beams that returned something usable (finite, within the laser's range)."""
    r = np.asarray(ranges_m)
    with np.errstate(invalid="ignore"):
        return np.isfinite(r) & (r >= geom.min_range_m) & (r <= geom.max_range_m)


def assemble(lines: ScanLines, geom: ScannerConfig, first_line: int = 0) -> Cloud:
    """Turn scan lines into the sensor-frame cloud, dropping beams with no return.

    Args:
        lines: a block of scan lines (a whole sweep, or the part swept so far).
        geom: the scanner settings and calibration.
        first_line: index of the block's first line within its sweep (for ``Cloud.line``).

    Returns:
        The :class:`Cloud`, points in line order then beam order.
    """
    ok = valid_returns(lines.ranges_m, geom)
    origins, directions = beam_rays(lines.phi_deg, geom)
    r = lines.ranges_m[ok].astype(np.float64)
    points = origins[ok] + directions[ok] * r[:, None]
    labels = lines.labels[ok] if lines.labels is not None else None
    line_index = np.nonzero(ok)[0].astype(np.int32) + first_line
    return Cloud(points=points, labels=labels, line=line_index)


def concat(blocks: Sequence[ScanLines]) -> ScanLines:
    """Join consecutive blocks of lines into one."""
    labels = None
    if blocks and all(b.labels is not None for b in blocks):
        labels = np.concatenate([b.labels for b in blocks])
    return ScanLines(stamp_ms=np.concatenate([b.stamp_ms for b in blocks]),
                     ranges_m=np.concatenate([b.ranges_m for b in blocks]),
                     phi_deg=np.concatenate([b.phi_deg for b in blocks]), labels=labels)
