"""The one output channel of the console: every message is a printed line and an utterance.

:class:`Announcer` keeps the order: a message is printed (unless the mode is speech-only) and
handed to the speaker (unless the mode is screen-reader, where the user's own screen reader
speaks the printed line) under one lock, and recorded in a bounded history for ``r`` (repeat)
and ``R`` (read back).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from app.speech import Priority, Speaker

Mode = Literal["self-voicing", "screen-reader", "speech-only"]
MODES: tuple[Mode, ...] = ("self-voicing", "screen-reader", "speech-only")
Printer = Callable[[str], None]


@dataclass(frozen=True)
class Announcement:
    """One message as it was announced.

    Attributes:
        text: the line (several lines are joined for speech, kept apart in ``lines``).
        priority: the speech priority it was given.
        t: the announcer's clock when it was announced.
        lines: the printed lines (one, unless it came from :meth:`Announcer.announce_lines`).
        tag: what the action that said it calls it (``around_me``), or "".
    """

    text: str
    priority: str
    t: float
    lines: tuple[str, ...]
    tag: str = ""


def print_line(line: str) -> None:
    """The default printer: one line on the current ``sys.stdout``, flushed.

    Looked up at call time, so the front end's prompt line
    (:func:`app.console.lines.prompted_stdout`) writes it over the prompt.
    """
    print(line, flush=True)


class Announcer:
    """Prints, speaks and remembers each message, in order.

    Args:
        speaker: the speech queue (None: nothing is spoken).
        mode: ``self-voicing`` (print and speak), ``screen-reader`` (print only) or
            ``speech-only`` (speak only).
        printer: writes one line (default :func:`print_line`).
        join: joins several lines into one utterance (from the catalogue).
        history_size: how many messages the history keeps.
        force_print: print even in speech-only mode (the speech backend is text only).
        clock: seconds, for the history.
    """

    def __init__(self, speaker: Speaker | None, mode: Mode = "self-voicing", *,
                 printer: Printer | None = None, join: str = ". ", history_size: int = 200,
                 force_print: bool = False,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if mode not in MODES:
            raise ValueError(f"mode {mode!r}: expected one of " + ", ".join(MODES))
        self.speaker = speaker
        self.mode = mode
        self._printer = printer or print_line
        self._join = join
        self._print = mode != "speech-only" or force_print
        self._speak = mode != "screen-reader" and speaker is not None
        self._clock = clock
        self._lock = threading.RLock()
        self.history: deque[Announcement] = deque(maxlen=history_size)

    def announce(self, text: str, priority: Priority = "info", *, remember: bool = True,
                 still_true: Callable[[], bool] | None = None) -> Announcement:
        """Print and say one line.

        Args:
            text: the message, already phrased (from the catalogue).
            priority: the speech priority (``urgent`` for hazards, ``browse`` for keys ...).
            remember: keep it in the history (False for repeats and read-backs).
            still_true: asked just before it is spoken; false drops it (a progress message
                whose scan is over is stale).

        Returns:
            The announcement.
        """
        return self.announce_lines([text], priority, remember=remember, still_true=still_true)

    def announce_lines(self, lines: Sequence[str], priority: Priority = "browse", *,
                       remember: bool = True, still_true: Callable[[], bool] | None = None,
                       tag: str = "", earcon: str = "", earcon_for: int = 0) -> Announcement:
        """Print several lines, each its own line, and say them as one utterance.

        One utterance, so that a later line cannot replace an earlier one in the speech queue
        (browse messages replace each other) and Escape stops them all.

        Args:
            lines: the lines, in reading order.
            priority: the speech priority.
            remember: keep it in the history.
            still_true: see :meth:`announce`.
            tag: what to call it (see :attr:`Announcement.tag`).
            earcon: a short sound (:data:`app.speech.earcons.EARCONS`) said in place of the
                first ``earcon_for`` lines when the speaker plays earcons: those lines are
                printed and remembered, but the earcon is heard instead of their words (a
                speaker that cannot play it says the words).
            earcon_for: how many of the first lines the earcon stands for.

        Returns:
            The announcement.
        """
        lines = tuple(line for line in lines if line)
        text = self._joined(lines)
        spoken = text
        cue = bool(earcon) and self.plays_earcons
        if cue:
            spoken = self._joined(lines[earcon_for:])
        item = Announcement(text, priority, self._clock(), lines, tag)
        with self._lock:
            if self._print:
                for line in lines:
                    self._printer(line)
            if self._speak and text:
                assert self.speaker is not None
                extra: dict[str, Any] = {"earcon": earcon} if cue else {}
                if still_true is not None:
                    extra["still_true"] = still_true
                self.speaker.say(spoken, priority, **extra)
            if remember and text:
                self.history.append(item)
        return item

    def _joined(self, lines: Sequence[str]) -> str:
        return self._join.join(line.rstrip(".") for line in lines) if len(lines) > 1 else (
            lines[0] if lines else "")

    @property
    def plays_earcons(self) -> bool:
        """What is spoken can have an earcon in it (a speaker that plays them)."""
        return self._speak and bool(getattr(self.speaker, "plays_earcons", False))

    @property
    def last(self) -> Announcement | None:
        """The last message remembered, or None."""
        with self._lock:
            return self.history[-1] if self.history else None

    @property
    def speaks(self) -> bool:
        """This announcer speaks (not screen-reader mode, and there is a speaker)."""
        return self._speak

    def stop(self) -> None:
        """Stop speaking now and drop what is queued (Escape)."""
        if self.speaker is not None:
            self.speaker.stop()

    def hush(self) -> None:
        """Cut off information speech (what is speaking and what is queued) for a key the
        user pressed; warnings and urgent warnings go on."""
        hush = getattr(self.speaker, "hush", None)
        if hush is not None:
            hush()
