"""The thin prompt_toolkit front end: an inline application that feeds keys to a session.

Accessible by construction (``accessibility.md`` §2.7): not full screen (the scroll-back stays
linear), one plain prompt line with the cursor on it, every message a new line printed above
the prompt, no spinner, no box drawing, no colour (``NO_COLOR`` is honoured and nothing is
coloured anyway). Keys are handed in order to one worker thread that runs the session, so a
scan never freezes the prompt and printed lines keep their order.
"""

from __future__ import annotations

import contextlib
import logging
import os
import queue
import threading
from collections.abc import Callable

from prompt_toolkit.application import Application
from prompt_toolkit.formatted_text import StyleAndTextTuples
from prompt_toolkit.input import Input
from prompt_toolkit.key_binding import KeyBindings, KeyPressEvent
from prompt_toolkit.key_binding.key_processor import KeyPress
from prompt_toolkit.keys import Keys
from prompt_toolkit.layout import FormattedTextControl, HSplit, Layout, Window
from prompt_toolkit.output import ColorDepth, Output
from prompt_toolkit.patch_stdout import patch_stdout
from prompt_toolkit.styles import Style

from app.console.core import run_keys
from app.console.session import ConsoleSession

log = logging.getLogger("guidedog.console")

_NAMED: dict[str, str] = {
    Keys.ControlM: "enter", Keys.ControlJ: "enter", Keys.Escape: "escape",
    Keys.ControlI: "tab", Keys.ControlH: "backspace", Keys.Backspace: "backspace",
    Keys.Up: "up", Keys.Down: "down", Keys.Left: "left", Keys.Right: "right",
    Keys.Home: "home", Keys.End: "end", Keys.PageUp: "pageup", Keys.PageDown: "pagedown",
    Keys.Delete: "delete", Keys.ControlC: "c-c", Keys.ControlD: "c-d",
}
_IGNORED = {Keys.CPRResponse, Keys.Vt100MouseEvent, Keys.WindowsMouseEvent,
            Keys.BracketedPaste, Keys.ScrollUp, Keys.ScrollDown, Keys.Ignore}


def key_name(press: KeyPress) -> str | None:
    """The key map's name of a prompt_toolkit key press, or None for non-keys.

    Characters are themselves (``h``, ``H``, ``?``), space is ``space``, Return ``enter``,
    the arrows ``up``/``down``/``left``/``right``, control keys ``c-x``.
    """
    key = press.key
    if key in _IGNORED:
        return None
    if key in _NAMED:
        return _NAMED[key]
    if key == " ":
        return "space"
    if isinstance(key, Keys):
        return key.value
    return str(key) if key else None


class ConsoleApp:
    """Runs a :class:`ConsoleSession` in an inline prompt_toolkit application.

    Args:
        session: the console's logic.
        input: prompt_toolkit input (default: the terminal; tests: a pipe input).
        output: prompt_toolkit output (default: the terminal; tests: ``DummyOutput``).
        patch: print lines through ``patch_stdout`` so they appear above the prompt (off in
            tests that capture the printed lines themselves).
        start: run ``session.start()`` (source, first scan) when the application starts.
    """

    def __init__(self, session: ConsoleSession, *, input: Input | None = None,
                 output: Output | None = None, patch: bool = True, start: bool = True) -> None:
        self.session = session
        self._patch = patch
        self._start = start
        self._keys: queue.Queue[str | None] = queue.Queue()
        self._worker: threading.Thread | None = None
        self.exit_reason = "quit"
        no_color = "NO_COLOR" in os.environ
        if output is not None and hasattr(output, "enable_cpr"):
            output.enable_cpr = False  # no cursor-position queries: no stray escape replies
        self.application: Application[None] = Application(
            layout=Layout(HSplit([Window(FormattedTextControl(self._prompt, focusable=True,
                                                              show_cursor=True),
                                         height=1, dont_extend_height=True)])),
            key_bindings=self._bindings(), full_screen=False, mouse_support=False,
            style=Style([]), include_default_pygments_style=False,
            color_depth=ColorDepth.MONOCHROME if no_color else ColorDepth.DEPTH_1_BIT,
            erase_when_done=True, input=input, output=output)
        self.application.ttimeoutlen = 0.05  # a lone Escape acts at once

    def _prompt(self) -> StyleAndTextTuples:
        return [("", self.session.prompt()), ("[SetCursorPosition]", "")]

    def _bindings(self) -> KeyBindings:
        kb = KeyBindings()

        @kb.add(Keys.Any)
        def _any(event: KeyPressEvent) -> None:
            name = key_name(event.key_sequence[0])
            if name is not None:
                self._keys.put(name)

        @kb.add("c-c")
        def _interrupt(event: KeyPressEvent) -> None:
            self.exit_reason = "interrupted"
            self._keys.put("c-c")

        return kb

    def feed(self, name: str) -> None:
        """Queue one key by name, as if it had been pressed (for scripts)."""
        self._keys.put(name)

    # -- the worker --------------------------------------------------------------------

    def _work(self) -> None:
        try:
            run_keys(self.session, self._keys, self._start, after=self._invalidate)
        finally:
            self._call(self._exit)

    def _invalidate(self) -> None:
        self._call(self.application.invalidate)

    def _call(self, fn: Callable[[], None]) -> None:
        loop = self.application.loop
        if loop is not None and not loop.is_closed():
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(fn)

    def _exit(self) -> None:
        future = self.application.future
        if self.application.is_running and future is not None and not future.done():
            self.application.exit()

    def _pre_run(self) -> None:
        self._worker = threading.Thread(target=self._work, name="guidedog-console",
                                        daemon=True)
        self._worker.start()

    def run(self) -> str:
        """Run until the user quits; return why the session ended (``quit``,
        ``interrupted``)."""
        ctx = patch_stdout(raw=True) if self._patch else contextlib.nullcontext()
        with ctx:
            try:
                self.application.run(pre_run=self._pre_run, handle_sigint=False)
            except (KeyboardInterrupt, EOFError):
                self.exit_reason = "interrupted"
            finally:
                self._keys.put(None)
                if self._worker is not None:
                    self._worker.join(timeout=30)
        return self.exit_reason
