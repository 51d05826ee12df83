"""A device on a pseudo-terminal: a daemon thread serving the master side.

The client opens :attr:`PtyDevice.path` (the slave) like a serial device. The emulator keeps
its own slave descriptor open, so a client closing and reopening the port does not make the
master fail with EIO (``hardware.md`` §3.4).
"""

from __future__ import annotations

import contextlib
import errno
import os
import select
import threading
import tty

_OUT_LIMIT = 1 << 20


class PtyDevice:
    """Base of the emulators: override :meth:`on_bytes` and optionally :meth:`tick`.

    Args:
        name: the thread's name (for debugging).
    """

    def __init__(self, name: str) -> None:
        self.name = name
        master, slave = os.openpty()
        tty.setraw(slave)
        tty.setraw(master)
        os.set_blocking(master, False)
        self._master: int | None = master
        self._slave: int | None = slave
        self.path = os.ttyname(slave)
        self._out = bytearray()
        self._out_lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.gone = False
        self.stalled = False
        self.bytes_in = 0

    # --- life cycle -------------------------------------------------------------------------

    def start(self) -> None:
        """Start serving (a daemon thread)."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Stop the thread and close both descriptors."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)
        self._close_fds()

    def vanish(self) -> None:
        """The device goes away: close the pseudo-terminal (the client then gets EIO)."""
        self.gone = True
        self._stop.set()
        self._close_fds()

    def _close_fds(self) -> None:
        for attr in ("_master", "_slave"):
            fd = getattr(self, attr)
            if fd is not None:
                setattr(self, attr, None)
                with contextlib.suppress(OSError):
                    os.close(fd)

    def __enter__(self) -> PtyDevice:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- for subclasses ---------------------------------------------------------------------

    def send(self, data: bytes) -> None:
        """Queue bytes for the client (dropped beyond 1 MiB: nobody reads them)."""
        with self._out_lock:
            if len(self._out) + len(data) <= _OUT_LIMIT:
                self._out += data

    def pending_out(self) -> int:
        """Bytes queued and not yet written."""
        with self._out_lock:
            return len(self._out)

    def drop_output(self) -> None:
        """Forget everything queued."""
        with self._out_lock:
            self._out.clear()

    def on_bytes(self, data: bytes) -> None:
        """Bytes from the client."""
        raise NotImplementedError

    def tick(self) -> float:
        """Called every loop; return the longest real time (s) to wait before the next call."""
        return 0.05

    # --- the loop ---------------------------------------------------------------------------

    def _run(self) -> None:
        while not self._stop.is_set():
            master = self._master
            if master is None:
                return
            wait = max(0.0, min(self.tick(), 0.05))
            if self._stop.is_set() or self._master is None:
                return
            want_write = bool(self.pending_out()) and not self.stalled
            try:
                r, w, _ = select.select([master], [master] if want_write else [], [], wait)
            except (OSError, ValueError):
                return
            try:
                if r:
                    data = os.read(master, 65536)
                    if data:
                        self.bytes_in += len(data)
                        if not self.stalled:
                            self.on_bytes(data)
                if w:
                    with self._out_lock:
                        chunk = bytes(self._out[:65536])
                    if chunk and not self.stalled:
                        n = os.write(master, chunk)
                        with self._out_lock:
                            del self._out[:n]
            except BlockingIOError:
                continue
            except OSError as exc:
                if exc.errno in (errno.EIO, errno.EBADF):
                    if self._stop.wait(0.01):
                        return
                    continue
                raise
