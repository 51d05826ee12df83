"""The plain line-mode front end, for screen-reader mode: keys in, one new line per message.

A screen reader reads what is new on the screen. This front end writes nothing but the
messages, each as one plain line (no prompt to erase and draw again, no cursor-position query
``ESC [6n``, no blank padding, no escape sequence at all), and reads the keys one at a time
from the terminal in cbreak mode, without echo, from before the first scan, so keys typed
while it starts are neither echoed raw nor lost. Speaking is left to the user's screen reader
(the announcer speaks nothing in screen-reader mode).

Keys are decoded from the bytes a terminal sends (arrows ``ESC [ A``..., Page Up and Down,
Shift+Tab, a lone Escape) into the key map's names and handed, in order, to one worker thread
that runs the session, as :class:`~app.console.app.ConsoleApp` does.
"""

from __future__ import annotations

import contextlib
import os
import queue
import select
import threading
from collections.abc import Iterator
from typing import IO

from app.console.core import SessionCore, run_keys

ESCAPE_WAIT_S = 0.05
"""A lone Escape byte followed by nothing within this time is the Escape key."""

SEQUENCES: dict[bytes, str] = {
    b"\x1b[A": "up", b"\x1b[B": "down", b"\x1b[C": "right", b"\x1b[D": "left",
    b"\x1bOA": "up", b"\x1bOB": "down", b"\x1bOC": "right", b"\x1bOD": "left",
    b"\x1b[H": "home", b"\x1b[F": "end", b"\x1b[1~": "home", b"\x1b[4~": "end",
    b"\x1b[5~": "pageup", b"\x1b[6~": "pagedown", b"\x1b[3~": "delete", b"\x1b[Z": "s-tab",
}
"""Escape sequences of the keys the key map names."""

BYTES: dict[bytes, str] = {
    b"\r": "enter", b"\n": "enter", b"\t": "tab", b"\x7f": "backspace", b"\x08": "backspace",
    b" ": "space", b"\x03": "c-c", b"\x04": "c-d", b"\x1b": "escape",
}


def decode(data: bytes) -> tuple[list[str], bytes]:
    """Key names in a chunk of terminal input, and the bytes of an unfinished sequence.

    Args:
        data: bytes read from the terminal (may end inside an escape sequence).

    Returns:
        ``(names, rest)``: the keys, in order; ``rest`` starts an escape sequence that needs
        more bytes (the caller waits :data:`ESCAPE_WAIT_S`, then calls :func:`flush`).
    """
    names: list[str] = []
    i = 0
    while i < len(data):
        if data[i:i + 1] == b"\x1b":
            found = next((s for s in SEQUENCES if data.startswith(s, i)), None)
            if found is not None:
                names.append(SEQUENCES[found])
                i += len(found)
                continue
            tail = data[i:]
            if any(s.startswith(tail) for s in SEQUENCES) and len(tail) < 4:
                return names, tail
            if len(tail) > 1 and tail[1:2] in (b"[", b"O"):
                # an escape sequence we do not name: skip it whole (up to its final byte)
                j = i + 2
                while j < len(data) and not (0x40 <= data[j] <= 0x7E):
                    j += 1
                i = j + 1
                continue
            names.append("escape")
            i += 1
            continue
        # one UTF-8 character
        j = i + 1
        while j < len(data) and (data[j] & 0xC0) == 0x80:
            j += 1
        raw = data[i:j]
        i = j
        if raw in BYTES:
            names.append(BYTES[raw])
            continue
        text = raw.decode("utf-8", errors="ignore")
        if text and text.isprintable():
            names.append(text)
    return names, b""


def flush(rest: bytes) -> list[str]:
    """The keys of an unfinished sequence nothing followed: a lone Escape, or Alt+key."""
    if not rest:
        return []
    names, more = decode(rest[1:]) if len(rest) > 1 else ([], b"")
    return ["escape", *names, *flush(more)]


@contextlib.contextmanager
def cbreak(fd: int) -> Iterator[None]:
    """The terminal in cbreak mode (keys one at a time, no echo; Ctrl-C still interrupts),
    restored afterwards; nothing when ``fd`` is not a terminal."""
    if not os.isatty(fd):
        yield
        return
    import termios
    import tty

    old = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd, termios.TCSANOW)
        yield
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, old)


class LineConsole:
    """Runs a :class:`~app.console.core.SessionCore` on a terminal, one plain line a message.

    Args:
        session: the console's logic (its announcer prints the lines).
        stdin: where keys come from (default: the process's standard input).
        start: run ``session.start()`` first (source, first scan).
    """

    def __init__(self, session: SessionCore, *, stdin: IO[bytes] | None = None,
                 start: bool = True) -> None:
        self.session = session
        self._fd = (stdin.fileno() if stdin is not None else 0)
        self._start = start
        self._keys: queue.Queue[str | None] = queue.Queue()
        self.exit_reason = "quit"

    def _work(self) -> None:
        try:
            run_keys(self.session, self._keys, self._start)
        finally:
            self._keys.put(None)

    def _read(self, worker: threading.Thread) -> None:
        rest = b""
        while worker.is_alive():
            ready, _, _ = select.select([self._fd], [], [], ESCAPE_WAIT_S if rest else 0.1)
            if not ready:
                for name in flush(rest):
                    self._put(name)
                rest = b""
                continue
            chunk = os.read(self._fd, 256)
            if not chunk:  # end of input
                self._keys.put(None)
                return
            names, rest = decode(rest + chunk)
            for name in names:
                self._put(name)

    def _put(self, name: str) -> None:
        if name == "c-c":
            self.exit_reason = "interrupted"
        self._keys.put(name)

    def run(self) -> str:
        """Run until the user quits; return why the session ended (``quit``,
        ``interrupted``)."""
        worker = threading.Thread(target=self._work, name="guidedog-console", daemon=True)
        with cbreak(self._fd):
            worker.start()
            try:
                self._read(worker)
            except KeyboardInterrupt:
                self.exit_reason = "interrupted"
                self._keys.put("c-c")
            finally:
                worker.join(timeout=30)
        return self.exit_reason


__all__ = ["LineConsole", "decode", "flush"]
