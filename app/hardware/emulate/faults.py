"""Fault injection for the emulators, chosen by flag (``guidedog emulate --faults LIST``)."""

from __future__ import annotations

import threading
from collections.abc import Iterable

#: Every fault flag and what it does once triggered.
FAULTS: dict[str, str] = {
    "laser-corrupt": "the laser damages one byte of every scan (checksums then fail)",
    "laser-checksum": "the laser sends scans with a wrong sum char",
    "laser-stall": "the laser stops answering (the port stays open)",
    "laser-vanish": "the laser goes away (its pseudo-terminal closes)",
    "servo-overload": "the servo reports overload and its torque shuts down",
    "servo-stall": "the servo stops answering (the port stays open)",
    "servo-vanish": "the servo goes away (its pseudo-terminal closes)",
    "servo-forged": "the servo's next 50 answers to a position read each come after a forged "
                    "status packet saying position 0",
}


def parse_faults(text: str | Iterable[str]) -> frozenset[str]:
    """A comma-separated list (or an iterable) of fault flags, checked.

    Raises:
        ValueError: an unknown flag (the message lists the known ones).
    """
    items = text.split(",") if isinstance(text, str) else list(text)
    names = frozenset(s.strip() for s in items if s.strip())
    unknown = sorted(names - FAULTS.keys())
    if unknown:
        raise ValueError(f"unknown fault {', '.join(unknown)}; known: {', '.join(FAULTS)}")
    return names


class FaultPlan:
    """Which faults are injected and when: ``delay_ms`` emulated ms after the first MD stream.

    Both emulators share one plan, so a fault strikes mid-sweep whichever device it hits.
    """

    def __init__(self, faults: Iterable[str] = (), delay_ms: float = 2000.0) -> None:
        self.faults = parse_faults(faults)
        self.delay_ms = delay_ms
        self._armed_at: float | None = None
        self._lock = threading.Lock()

    def arm(self, now_ms: float) -> None:
        """Start the countdown (the first time only)."""
        with self._lock:
            if self._armed_at is None:
                self._armed_at = now_ms

    def active(self, name: str, now_ms: float) -> bool:
        """Whether ``name`` is injected and has been triggered by ``now_ms``."""
        if name not in self.faults:
            return False
        with self._lock:
            return self._armed_at is not None and now_ms >= self._armed_at + self.delay_ms
