"""The console's terminal front end: keys in, one new plain line per message.

A screen reader reads what is new on the screen. In screen-reader mode this front end writes
nothing but the messages, each as one plain line (no prompt to erase and draw again, no
cursor-position query ``ESC [6n``, no blank padding, no escape sequence at all); speaking is
left to the user's screen reader (the announcer speaks nothing in that mode).

In self-voicing and speech-only mode it also keeps one minimal prompt (``guidedog> ``, or the
elements list's ``list wa> ``) on the last line, with the cursor after it, drawn once the
session has done a key and waits for the next (:class:`PromptLine`). A message is written over
the prompt (a carriage return, spaces, a carriage return: still no escape sequence), and the
prompt is drawn again only when the key's work is over: once a key, never once a line, and
not at all while the same prompt stands.

Keys are read one at a time from the terminal in cbreak mode, without echo, from before the
first scan, so keys typed while it starts are neither echoed raw nor lost.

Keys are decoded from the bytes a terminal sends (arrows ``ESC [ A``..., Page Up and Down,
Shift+Tab, a lone Escape) by prompt_toolkit's VT100 parser into the key map's names
(:class:`KeyDecoder`) and handed, in order, to one worker thread that runs the session
(:func:`~app.console.core.run_keys`). Only prompt_toolkit's input side is used: it draws
nothing, so nothing is redrawn.
"""

from __future__ import annotations

import codecs
import contextlib
import os
import queue
import select
import sys
import threading
import unicodedata
from collections.abc import Callable, Iterator
from typing import IO, TextIO

from prompt_toolkit.input.vt100_parser import Vt100Parser
from prompt_toolkit.key_binding.key_processor import KeyPress
from prompt_toolkit.keys import Keys

from app.console.core import SessionCore, run_keys

ESCAPE_WAIT_S = 0.05
"""A lone Escape byte followed by nothing within this time is the Escape key."""

NAMES: dict[str, str] = {
    Keys.Up.value: "up", Keys.Down.value: "down", Keys.Left.value: "left",
    Keys.Right.value: "right", Keys.Home.value: "home", Keys.End.value: "end",
    Keys.PageUp.value: "pageup", Keys.PageDown.value: "pagedown", Keys.Delete.value: "delete",
    Keys.BackTab.value: "s-tab", Keys.ControlM.value: "enter", Keys.ControlJ.value: "enter",
    Keys.ControlI.value: "tab", Keys.ControlH.value: "backspace", Keys.ControlC.value: "c-c",
    Keys.ControlD.value: "c-d", Keys.Escape.value: "escape", " ": "space",
}
"""The key map's names of the keys prompt_toolkit's parser reports (by its key values)."""


class KeyDecoder:
    """Terminal input bytes to the key map's names, with prompt_toolkit's VT100 parser.

    The parser knows the escape sequences terminals send (arrows, Page Up and Down, Shift+Tab,
    function keys, bracketed paste, cursor-position replies); the keys the key map has no name
    for (function keys, Shift+arrows) are dropped whole, never typed as their bytes. Bytes are
    decoded as UTF-8 incrementally, so a character split between two reads is one key.
    """

    def __init__(self) -> None:
        self._names: list[str] = []
        self._parser = Vt100Parser(self._key)
        self._utf8 = codecs.getincrementaldecoder("utf-8")(errors="ignore")
        self.pending = False
        """True while the input ends inside a possible escape sequence (:meth:`flush` ends it)."""

    def _key(self, press: KeyPress) -> None:
        key = press.key.value if isinstance(press.key, Keys) else press.key
        name = NAMES.get(key)
        if name is None and not isinstance(press.key, Keys) and key.isprintable():
            name = key
        if name is not None:
            self._names.append(name)

    def feed(self, data: bytes) -> list[str]:
        """The keys completed by ``data``, in order."""
        text = self._utf8.decode(data)
        self._parser.feed(text)
        if text:
            self.pending = "\x1b" in text[-8:]
        return self._take()

    def flush(self) -> list[str]:
        """The keys of an unfinished sequence nothing followed: a lone Escape, or Alt+key."""
        self._parser.flush()
        self.pending = False
        return self._take()

    def _take(self) -> list[str]:
        names, self._names = self._names, []
        return names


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


def cells(text: str) -> int:
    """How many terminal cells ``text`` takes (wide East Asian characters two, combining
    marks none)."""
    return sum(0 if unicodedata.combining(ch) else
               2 if unicodedata.east_asian_width(ch) in "WF" else 1 for ch in text)


class PromptLine:
    """A text stream that keeps one prompt on the last line of the terminal.

    Everything written goes to ``out``; before the first write, a prompt on the screen is
    wiped (``\\r``, as many spaces as it takes, ``\\r``), so the message takes its line and
    no blank line is left. :meth:`show` draws the prompt (nothing when that prompt already
    stands); a complete line written while the console is idle (something said between keys)
    puts the prompt back after it.

    Args:
        out: the terminal's text stream.
    """

    def __init__(self, out: TextIO) -> None:
        self._out = out
        self._lock = threading.RLock()
        self._shown: str | None = None
        self._wanted: str | None = None
        self.drawn = 0
        """How many times a prompt was drawn (for the tests' counts)."""

    def write(self, text: str) -> int:
        """Write ``text`` where the prompt stands (see the class)."""
        with self._lock:
            if not text:
                return 0
            self._wipe()
            self._out.write(text)
            if text.endswith("\n") and self._wanted is not None:
                self._draw(self._wanted)
            return len(text)

    def flush(self) -> None:
        """Flush the terminal's stream."""
        with self._lock:
            self._out.flush()

    def show(self, prompt: str) -> None:
        """Draw ``prompt`` on the last line and keep it there while the console waits."""
        with self._lock:
            self._wanted = prompt
            if self._shown != prompt:
                self._wipe()
                self._draw(prompt)

    def busy(self) -> None:
        """A key is being done: lines written now do not bring the prompt back."""
        with self._lock:
            self._wanted = None

    def clear(self) -> None:
        """Wipe the prompt for good (the session is over)."""
        with self._lock:
            self._wanted = None
            self._wipe()
            self._out.flush()

    def _wipe(self) -> None:
        if self._shown is not None:
            self._out.write("\r" + " " * cells(self._shown) + "\r")
            self._shown = None

    def _draw(self, prompt: str) -> None:
        self._out.write(prompt)
        self._out.flush()
        self._shown = prompt
        self.drawn += 1

    def isatty(self) -> bool:
        """Whether the terminal's stream is a terminal."""
        return self._out.isatty()

    def __getattr__(self, name: str) -> object:
        return getattr(self._out, name)


@contextlib.contextmanager
def prompted_stdout(line: PromptLine) -> Iterator[None]:
    """``sys.stdout`` is ``line`` inside the block, so every printed message goes over the
    prompt, then the prompt is wiped and ``sys.stdout`` restored."""
    old = sys.stdout
    sys.stdout = line
    try:
        yield
    finally:
        sys.stdout = old
        line.clear()


class LineConsole:
    """Runs a :class:`~app.console.core.SessionCore` on a terminal, one plain line a message.

    Args:
        session: the console's logic (its announcer prints the lines).
        stdin: where keys come from (default: the process's standard input).
        start: run ``session.start()`` first (source, first scan).
        prompt: keep the session's prompt on the last line (self-voicing and speech-only
            mode) when the output is a terminal; False: messages only (screen-reader mode).
        out: where the prompt is drawn (default: ``sys.stdout``, which then goes through the
            prompt while the console runs, so printed messages land above it).
    """

    def __init__(self, session: SessionCore, *, stdin: IO[bytes] | None = None,
                 start: bool = True, prompt: bool = False, out: TextIO | None = None) -> None:
        self.session = session
        self._fd = (stdin.fileno() if stdin is not None else 0)
        self._start = start
        self._keys: queue.Queue[str | None] = queue.Queue()
        self.exit_reason = "quit"
        if prompt and out is None and not sys.stdout.isatty():
            prompt = False   # output to a file or a pipe: the messages only, never a prompt
        self._patch = prompt and out is None
        self.prompt_line = PromptLine(out or sys.stdout) if prompt else None
        self._turn = threading.Lock()

    def _work(self) -> None:
        after: Callable[[], None] | None = self._idle if self.prompt_line else None
        try:
            run_keys(self.session, self._keys, self._start, after=after)
        finally:
            self._keys.put(None)

    def _idle(self) -> None:
        """After the start and after each key: the prompt, once nothing more is waiting."""
        line = self.prompt_line
        if line is None:
            return
        with self._turn:   # no key can come between the look at the queue and the prompt
            if not self._keys.empty():
                return
            if self.session.done:
                line.clear()
            else:
                line.show(self.session.prompt())

    def _read(self, worker: threading.Thread) -> None:
        keys = KeyDecoder()
        while worker.is_alive():
            wait = ESCAPE_WAIT_S if keys.pending else 0.1
            ready, _, _ = select.select([self._fd], [], [], wait)
            if not ready:
                for name in keys.flush():
                    self._put(name)
                continue
            chunk = os.read(self._fd, 256)
            if not chunk:  # end of input
                for name in keys.flush():
                    self._put(name)
                self._keys.put(None)
                return
            for name in keys.feed(chunk):
                self._put(name)

    def _put(self, name: str) -> None:
        if name == "c-c":
            self.exit_reason = "interrupted"
        with self._turn:
            self._keys.put(name)
            if self.prompt_line is not None:
                self.prompt_line.busy()

    def run(self) -> str:
        """Run until the user quits; return why the session ended (``quit``,
        ``interrupted``)."""
        worker = threading.Thread(target=self._work, name="guidedog-console", daemon=True)
        patched = (prompted_stdout(self.prompt_line) if self._patch and self.prompt_line
                   else contextlib.nullcontext())
        with cbreak(self._fd), patched:
            worker.start()
            try:
                self._read(worker)
            except KeyboardInterrupt:
                self.exit_reason = "interrupted"
                self._keys.put("c-c")
            finally:
                worker.join(timeout=30)
        return self.exit_reason


__all__ = ["KeyDecoder", "LineConsole", "PromptLine", "cells", "prompted_stdout"]
