"""The speech priority queue: which message speaks next, and what a new one interrupts.

Modelled on speech-dispatcher's priority categories and Soundscape's callout queue
(``accessibility.md`` §1.1, §3.2). Pure logic with an injected clock, no threads: the
:class:`~app.speech.speaker.Speaker` drives it.

Rules, by priority (highest first):

- ``urgent`` (imminent hazard): clears everything queued below urgent and interrupts
  whatever is speaking, unless that is itself an urgent warning: one urgent warning is never
  cut off by another (speech-dispatcher's ``important``); the new one speaks right after.
- ``warning``: queues ahead of everything but urgent; never interrupts.
- ``info`` (scan results, errors): queues in order.
- ``browse`` (the user's own keys): the latest key wins: it interrupts a browse or progress
  message that is speaking and replaces a browse message that is queued.
- ``progress``: while something speaks, only the latest progress message is kept (so the last
  of a series is always said); a speaking progress message is interrupted by browse and urgent.

A queued message whose ``still_true()`` is false when its turn comes is dropped. A repeat of
a message (same text and priority) within ``merge_window_s`` of the first is merged into it,
i.e. dropped, while the first is queued, speaking, or was said in full; browse messages are
never merged (the user asked for them).
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

Priority = Literal["urgent", "warning", "info", "browse", "progress"]
PRIORITIES: tuple[Priority, ...] = ("urgent", "warning", "info", "browse", "progress")
RANK = {p: i for i, p in enumerate(PRIORITIES)}

log = logging.getLogger("guidedog.speech")


@dataclass(eq=False)
class Message:
    """One request to speak.

    Attributes:
        text: what to say.
        priority: one of :data:`PRIORITIES`.
        still_true: asked just before the message is spoken; false drops it.
        merge: whether repeats within the merge window are merged.
        requested: the clock time of the request.
        seq: request order.
        interrupted: set when it was cut off while speaking.
        earcon: a short sound played before the text (:mod:`app.speech.earcons`), or "".
    """

    text: str
    priority: Priority
    still_true: Callable[[], bool] | None = None
    merge: bool = True
    requested: float = 0.0
    seq: int = 0
    interrupted: bool = field(default=False)
    earcon: str = ""

    @property
    def key(self) -> tuple[str, str]:
        """What makes two messages "the same" for merging."""
        return (self.priority, self.text)


@dataclass
class Outcome:
    """What :meth:`SpeechQueue.submit` decided.

    Attributes:
        accepted: false when the message was merged with an earlier one.
        interrupt: the message speaking now that must be cut off, if any.
        dropped: queued messages removed because of the new one.
    """

    accepted: bool
    interrupt: Message | None = None
    dropped: list[Message] = field(default_factory=list)


class SpeechQueue:
    """The queue's state: the message speaking now and the ones waiting."""

    def __init__(self, clock: Callable[[], float], merge_window_s: float = 2.0) -> None:
        """Start empty.

        Args:
            clock: monotonic seconds (inject a fake one in tests).
            merge_window_s: repeats within this many seconds are merged.
        """
        self._clock = clock
        self.merge_window_s = merge_window_s
        self.current: Message | None = None
        self.pending: list[Message] = []
        self._said: dict[tuple[str, str], float] = {}
        self._seq = itertools.count(1)

    def make(self, text: str, priority: Priority, still_true: Callable[[], bool] | None = None,
             merge: bool | None = None, earcon: str = "") -> Message:
        """A new message stamped with the clock and the next sequence number (and the
        earcon to play before it, if any).

        Raises:
            ValueError: an unknown priority.
        """
        if priority not in RANK:
            raise ValueError(f"priority {priority!r}: expected one of " + ", ".join(PRIORITIES))
        return Message(text, priority, still_true,
                       priority != "browse" if merge is None else merge,
                       self._clock(), next(self._seq), earcon=earcon)

    def _is_repeat(self, msg: Message) -> bool:
        if not msg.merge:
            return False
        if any(m.key == msg.key for m in self.pending):
            return True
        if self.current is not None and self.current.key == msg.key:
            return True
        said = self._said.get(msg.key)
        return said is not None and msg.requested - said < self.merge_window_s

    def submit(self, msg: Message) -> Outcome:
        """Apply the rules to a new message (see the module docstring).

        Args:
            msg: from :meth:`make`.

        Returns:
            What was decided; the caller cuts off ``interrupt``.
        """
        now = msg.requested
        self._said = {k: t for k, t in self._said.items() if now - t < self.merge_window_s}
        if self._is_repeat(msg):
            return Outcome(accepted=False)
        current = self.current
        interrupt: Message | None = None
        if msg.priority == "urgent":
            dropped = [m for m in self.pending if m.priority != "urgent"]
            if current is not None and current.priority != "urgent":
                interrupt = current
        elif msg.priority == "browse":
            dropped = [m for m in self.pending if m.priority == "browse"]
            if current is not None and current.priority in ("browse", "progress"):
                interrupt = current
        elif msg.priority == "progress":
            dropped = [m for m in self.pending if m.priority == "progress"]
        else:
            dropped = []
        self.pending = [m for m in self.pending if m not in dropped]
        self.pending.append(msg)
        if interrupt is not None:
            interrupt.interrupted = True
        return Outcome(accepted=True, interrupt=interrupt, dropped=dropped)

    def next(self) -> tuple[Message | None, list[Message]]:
        """Take the next message to speak and make it current.

        Messages whose ``still_true()`` is false (or raises) are dropped on the way.

        Returns:
            The message (None when nothing is left) and the stale messages dropped.
        """
        stale: list[Message] = []
        while self.pending:
            msg = min(self.pending, key=lambda m: (RANK[m.priority], m.seq))
            self.pending.remove(msg)
            if msg.still_true is not None and not self._holds(msg):
                stale.append(msg)
                continue
            self.current = msg
            return msg, stale
        return None, stale

    @staticmethod
    def _holds(msg: Message) -> bool:
        check = msg.still_true
        try:
            return check is None or bool(check())
        except Exception:  # a broken check must not stop speech
            log.exception("still_true of %r failed; dropping the message", msg.text)
            return False

    def finish(self, msg: Message, completed: bool) -> None:
        """The current message ended, in full or cut off."""
        if completed:
            self._said[msg.key] = self._clock()
        if self.current is msg:
            self.current = None

    def stop(self) -> tuple[Message | None, list[Message]]:
        """Drop everything queued and cut off what is speaking (the Escape key).

        Returns:
            The message to cut off (or None) and the queued ones dropped.
        """
        dropped, self.pending = self.pending, []
        current = self.current
        if current is not None:
            current.interrupted = True
        return current, dropped

    def hush(self, keep: tuple[str, ...] = ("urgent", "warning")) -> tuple[Message | None,
                                                                          list[Message]]:
        """Drop what is queued and cut off what is speaking, except the ``keep`` priorities
        (a key the user pressed cuts information speech, never a warning).

        Returns:
            The message to cut off (or None) and the queued ones dropped.
        """
        dropped = [m for m in self.pending if m.priority not in keep]
        self.pending = [m for m in self.pending if m.priority in keep]
        current = self.current
        if current is None or current.priority in keep:
            return None, dropped
        current.interrupted = True
        return current, dropped

    @property
    def idle(self) -> bool:
        """Nothing speaking and nothing queued."""
        return self.current is None and not self.pending
