"""Termination signals turned into an exception, so every exit unwinds like Ctrl-C.

By default SIGTERM, SIGHUP and SIGQUIT end the process at once: no ``finally`` runs, so a
servo's torque stays on and it keeps turning to its goal. Inside :func:`terminations_raise`
they raise :class:`Terminated` (a :class:`KeyboardInterrupt`) in the main thread instead, and
the code that switches the torque off, closes logs and removes temporary files runs as it does
for SIGINT. SIGKILL cannot be caught: see the README for what it leaves.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: The signals that end a run cleanly (SIGINT already raises KeyboardInterrupt).
SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP", "SIGQUIT")
                if hasattr(signal, name))


class Terminated(KeyboardInterrupt):
    """A termination signal arrived (handled as an interruption).

    Attributes:
        signum: the signal's number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextmanager
def terminations_raise() -> Iterator[None]:
    """Within the block, SIGTERM, SIGHUP and SIGQUIT raise :class:`Terminated`.

    Outside the main thread (where Python cannot set handlers) the block runs unchanged; the
    handlers found on entry are restored on exit, so blocks nest.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise) for s in SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
