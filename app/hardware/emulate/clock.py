"""Emulated time: real monotonic time, optionally running faster (``--time-scale``)."""

from __future__ import annotations

import time


class EmuClock:
    """Milliseconds since the clock was made, ``time_scale`` times faster than real time.

    Args:
        time_scale: emulated seconds per real second (e.g. 50: a 7.5 s sweep takes 0.15 s).
    """

    def __init__(self, time_scale: float = 1.0) -> None:
        if not time_scale > 0:
            raise ValueError(f"time scale must be positive, got {time_scale}")
        self.time_scale = float(time_scale)
        self._t0 = time.monotonic()

    def now_ms(self) -> float:
        """Emulated milliseconds."""
        return (time.monotonic() - self._t0) * 1000.0 * self.time_scale

    def real_s(self, emulated_ms: float) -> float:
        """Real seconds that ``emulated_ms`` emulated milliseconds take."""
        return emulated_ms / 1000.0 / self.time_scale
