"""Both emulated devices, coupled: the laser sees the scene at the servo's angle."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from app.config import ScannerConfig
from app.hardware.emulate.clock import EmuClock
from app.hardware.emulate.ex106 import Ex106Emulator
from app.hardware.emulate.faults import FaultPlan
from app.hardware.emulate.ranges import BoxRoom, RangeSource
from app.hardware.emulate.utm30lx import Utm30lxEmulator


class EmulatedRig:
    """The UTM-30LX and the EX-106+ on two pseudo-terminals, sharing a clock and a fault plan.

    Args:
        geom: the scanner settings (start position, degrees per unit, phi sign and zero).
        source: what the laser sees; a :class:`BoxRoom` by default.
        faults: fault flags (see :data:`app.hardware.emulate.faults.FAULTS`).
        time_scale: emulated time runs this many times faster than real time.
        fault_delay_s: emulated seconds after the first MD stream when the faults strike.
        servo_id: the emulated servo's id.
        servo_position: the servo's position at power-up.
        laser_clock_start_ms: the laser clock's value at start (near 2**24 to test wraps).
        seed: seed of the range noise and of the fault injector.
        noise: add the config's range noise and drop-outs to what the laser sees.
    """

    def __init__(self, geom: ScannerConfig, source: RangeSource | None = None,
                 faults: Iterable[str] = (), time_scale: float = 1.0,
                 fault_delay_s: float = 2.0, servo_id: int = 1, servo_position: int = 2048,
                 laser_clock_start_ms: int = 0, seed: int = 0, noise: bool = True) -> None:
        self.geom = geom
        self.clock = EmuClock(time_scale)
        self.faults = FaultPlan(faults, fault_delay_s * 1000.0)
        self.source = source if source is not None else BoxRoom(geom)
        self.servo = Ex106Emulator(self.clock, self.faults, servo_id, servo_position)
        self.laser = Utm30lxEmulator(self.source, self.clock, self.phi_at, self.faults,
                                     laser_clock_start_ms, seed, noise=geom if noise else None)

    def phi_at(self, times_ms: np.ndarray) -> np.ndarray:
        """Calibrated servo angle (degrees, sensor frame) at emulated times."""
        g = self.geom
        raw = (self.servo.positions_at(times_ms) - g.servo_start_position) \
            * g.servo_deg_per_unit
        return g.phi_sign * raw + g.servo_zero_deg

    @property
    def laser_path(self) -> str:
        """The laser's pseudo-terminal."""
        return self.laser.path

    @property
    def servo_path(self) -> str:
        """The servo's pseudo-terminal."""
        return self.servo.path

    def start(self) -> EmulatedRig:
        """Start serving both devices."""
        self.servo.start()
        self.laser.start()
        return self

    def stop(self) -> None:
        """Stop both and close their pseudo-terminals."""
        self.laser.stop()
        self.servo.stop()

    def __enter__(self) -> EmulatedRig:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
