"""What the emulated laser sees: a :class:`RangeSource`, and a box room to fall back on."""

from __future__ import annotations

import dataclasses
from typing import Protocol, runtime_checkable

import numpy as np

from app.config import ScannerConfig
from app.scan.lines import beam_rays


@runtime_checkable
class RangeSource(Protocol):
    """Ranges of one scan line given each beam's servo angle.

    ``app.sim.simulator.Simulator`` provides the same method for a scene file.
    """

    def line_ranges(self, phi_deg: np.ndarray) -> np.ndarray:
        """Ranges in metres of the ``B`` beams of one line.

        Args:
            phi_deg: ``(B,)`` servo angle of each beam at its own time, degrees, calibrated
                (sensor frame: sign and zero applied).

        Returns:
            ``(B,)`` metres; ``inf``, ``NaN`` or 0 for no return.
        """
        ...


class BoxRoom:
    """A 6 x 4 x 2.6 m empty room, the scanner 0.75 m above the floor (a ray-box intersection).

    The beams come from the project's one geometry (:func:`app.scan.lines.beam_rays`, with
    calibration off since ``phi_deg`` is already calibrated). Ranges are exact: the emulated
    laser adds the noise (as it does for the scene simulator).

    Args:
        geom: the scanner settings (beams, steps, optical offset).
        size_m: room length (x), width (y) and height (z).
        sensor_height_m: height of the scanner above the floor.
        sensor_xy_m: where the scanner stands, from the room's centre.
    """

    def __init__(self, geom: ScannerConfig, size_m: tuple[float, float, float] = (6.0, 4.0, 2.6),
                 sensor_height_m: float = 0.75,
                 sensor_xy_m: tuple[float, float] = (0.0, 0.0)) -> None:
        self.geom = dataclasses.replace(geom, phi_sign=1, servo_zero_deg=0.0)
        sx, sy, sz = size_m
        cx, cy = sensor_xy_m
        self.lo = np.array([-sx / 2 - cx, -sy / 2 - cy, -sensor_height_m])
        self.hi = np.array([sx / 2 - cx, sy / 2 - cy, sz - sensor_height_m])

    def line_ranges(self, phi_deg: np.ndarray) -> np.ndarray:
        """See :meth:`RangeSource.line_ranges`."""
        origins, dirs = beam_rays(np.asarray(phi_deg, dtype=np.float64)[None, :], self.geom)
        o, d = origins[0], dirs[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t_hi = (self.hi[None, :] - o) / d
            t_lo = (self.lo[None, :] - o) / d
        t_exit = np.where(d > 0, t_hi, np.where(d < 0, t_lo, np.inf))
        return np.min(t_exit, axis=1)


def add_noise(r: np.ndarray, geom: ScannerConfig, rng: np.random.Generator) -> np.ndarray:
    """Range noise and random drop-outs of the config (``scanner.md``: what a return looks like).

    Gaussian noise of ``noise_sigma_m`` (``noise_sigma_far_m`` beyond ``far_range_m``), capped
    at ``noise_max_m`` (``noise_max_far_m``); a ``dropout`` fraction of beams return nothing.
    """
    r = np.array(r, dtype=np.float64)
    far = r > geom.far_range_m
    sigma = np.where(far, geom.noise_sigma_far_m, geom.noise_sigma_m)
    cap = np.where(far, geom.noise_max_far_m, geom.noise_max_m)
    with np.errstate(invalid="ignore"):
        r = r + np.clip(rng.normal(size=r.shape) * sigma, -cap, cap)
    r[rng.random(r.shape) < geom.dropout] = np.inf
    return r
