"""The speaker: one interface over every backend, with the priority queue in front.

``make_speaker(config)`` picks the backend from ``speech.backend`` (``--speech``), falling
back, with one warning on stderr, when speech-dispatcher or espeak-ng is missing; it never
fails for want of a synthesiser. One daemon thread per speaker speaks the queue; ``say``
returns at once, and an interruption (``urgent``, ``stop``) cuts the utterance off from the
caller's thread, immediately.
"""

from __future__ import annotations

import logging
import shutil
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Literal

from app.config import Config, SpeechConfig
from app.speech.backends import (
    Backend,
    DonePlayback,
    EspeakBackend,
    NoneBackend,
    Playback,
    RecordBackend,
    TextBackend,
    Utterance,
    WavBackend,
)
from app.speech.queue import Message, Priority, SpeechQueue
from app.speech.speechd import SpeechdBackend, socket_path
from app.speech.voices import VoiceProfile, find_voice

log = logging.getLogger("guidedog.speech")


@dataclass(frozen=True)
class SpeechEvent:
    """What happened to a message, for trial logs (``trial-log.md``: speech, speech_end).

    Attributes:
        kind: ``start`` (began speaking), ``end`` (stopped), ``merged`` (a repeat, not said),
            ``dropped`` (cleared, replaced or no longer true, never said).
        text: the message.
        priority: its priority.
        t: the speaker's clock when it happened.
        completed: for ``end``: said in full (False: cut off).
        reason: for ``dropped``: ``cleared``, ``replaced``, ``stale`` or ``stopped``.
        spoken_s: for ``end``: how long the listener heard it, by the backend's own timing
            (:attr:`~app.speech.backends.Playback.spoken_s`; 0 when nothing was voiced).
    """

    kind: Literal["start", "end", "merged", "dropped"]
    text: str
    priority: str
    t: float
    completed: bool | None = None
    reason: str = ""
    spoken_s: float | None = None


Listener = Callable[[SpeechEvent], None]


class Speaker:
    """Speaks messages by priority through one backend (see :mod:`app.speech.queue`)."""

    def __init__(self, backend: Backend, voice: VoiceProfile, *, merge_window_s: float = 2.0,
                 clock: Callable[[], float] = time.monotonic,
                 listener: Listener | None = None) -> None:
        """Start the queue worker.

        Args:
            backend: what makes the sound.
            voice: the voice profile to speak with.
            merge_window_s: repeats within this many seconds are merged.
            clock: monotonic seconds, for merging and event times (a fake one in tests).
            listener: called with every :class:`SpeechEvent`, from the speaking thread or the
                caller's; it must be quick and must not call back into the speaker.
        """
        self.backend = backend
        self._voice = voice
        self._clock = clock
        self._listener = listener
        self._queue = SpeechQueue(clock, merge_window_s)
        self._cond = threading.Condition()
        self._playback: Playback | None = None
        self._closed = False
        self._failed_once = False
        self._thread = threading.Thread(target=self._run, name="guidedog-speech", daemon=True)
        self._thread.start()

    # -- the caller's side -------------------------------------------------------------

    @property
    def voice(self) -> VoiceProfile:
        """The voice profile in use."""
        return self._voice

    @property
    def plays_earcons(self) -> bool:
        """The backend plays earcons (espeak-ng, its WAV files and the recorder do; speech-
        dispatcher, text and none do not: words must stand in for them)."""
        return bool(getattr(self.backend, "earcons", False))

    def set_voice(self, voice: VoiceProfile) -> None:
        """Speak the next utterances with ``voice`` (e.g. faster after ``+``)."""
        with self._cond:
            self._voice = voice

    def say(self, text: str, priority: Priority = "info", *,
            still_true: Callable[[], bool] | None = None, merge: bool | None = None,
            earcon: str = "") -> bool:
        """Queue a message; returns at once.

        Args:
            text: what to say.
            priority: ``urgent``, ``warning``, ``info``, ``browse`` or ``progress``.
            still_true: asked just before speaking; false drops the message.
            merge: merge repeats within the merge window (default: yes, except browse).
            earcon: a short sound played first (:data:`app.speech.earcons.EARCONS`), when
                the backend :attr:`plays_earcons`; otherwise ignored.

        Returns:
            False when the message was merged with an earlier one (or the speaker is closed).

        Raises:
            ValueError: an unknown priority.
        """
        with self._cond:
            if self._closed:
                return False
            msg = self._queue.make(text, priority, still_true, merge, earcon)
            outcome = self._queue.submit(msg)
            playback = self._playback if outcome.interrupt is not None else None
            self._cond.notify_all()
        if playback is not None:
            playback.cancel()
        if not outcome.accepted:
            self._emit("merged", msg)
        for old in outcome.dropped:
            self._emit("dropped", old, reason="replaced" if old.priority == priority
                       else "cleared")
        return outcome.accepted

    def stop(self) -> None:
        """Stop speaking now and forget everything queued (the Escape key)."""
        with self._cond:
            current, dropped = self._queue.stop()
            playback = self._playback if current is not None else None
        if playback is not None:
            playback.cancel()
        for old in dropped:
            self._emit("dropped", old, reason="stopped")

    def hush(self) -> None:
        """Cut off information speech, speaking or queued; warnings go on (a key press)."""
        with self._cond:
            current, dropped = self._queue.hush()
            playback = self._playback if current is not None else None
        if playback is not None:
            playback.cancel()
        for old in dropped:
            self._emit("dropped", old, reason="stopped")

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until nothing is speaking or queued.

        Args:
            timeout: seconds; None waits as long as it takes.

        Returns:
            False when the timeout passed first.
        """
        with self._cond:
            return self._cond.wait_for(lambda: self._closed or self._queue.idle, timeout)

    def close(self, timeout: float = 2.0) -> None:
        """Cut off what is speaking, drop the queue, stop the worker, release the backend.

        Args:
            timeout: seconds to wait for the worker thread to end.
        """
        with self._cond:
            if self._closed:
                return
            self._closed = True
            current, _ = self._queue.stop()
            playback = self._playback if current is not None else None
            self._cond.notify_all()
        if playback is not None:
            playback.cancel()
        self._thread.join(timeout)
        self.backend.close()

    def __enter__(self) -> Speaker:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # -- the speaking thread -----------------------------------------------------------

    def _emit(self, kind: Literal["start", "end", "merged", "dropped"], msg: Message,
              completed: bool | None = None, reason: str = "",
              spoken_s: float | None = None) -> None:
        if self._listener is None:
            return
        try:
            self._listener(SpeechEvent(kind, msg.text, msg.priority, self._clock(), completed,
                                       reason, spoken_s))
        except Exception:  # a broken listener must not silence the speaker
            log.exception("speech listener failed")

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._closed or bool(self._queue.pending))
                if self._closed:
                    return
                msg, stale = self._queue.next()
                voice = self._voice
                if msg is None:
                    self._cond.notify_all()
            for old in stale:
                self._emit("dropped", old, reason="stale")
            if msg is not None:
                self._speak(msg, voice)

    def _speak(self, msg: Message, voice: VoiceProfile) -> None:
        playback: Playback
        try:
            playback = self.backend.start(Utterance(msg.text, msg.priority, voice, msg.seq,
                                                    msg.earcon if self.plays_earcons else ""))
            failed = False
        except Exception as exc:  # a synthesiser that fails must not stop the program
            if not self._failed_once:
                log.warning("speech backend %s failed (%s); messages are not spoken",
                            self.backend.name, exc)
                self._failed_once = True
            playback, failed = DonePlayback(), True
        with self._cond:
            self._playback = playback
            cut = msg.interrupted
        if cut:
            playback.cancel()
        self._emit("start", msg)
        completed = playback.wait() and not msg.interrupted and not failed
        error = getattr(playback, "error", "")
        if error and not self._failed_once:
            log.warning("speech backend %s could not play (%s); messages are not heard",
                        self.backend.name, error)
            self._failed_once = True
        spoken = float(getattr(playback, "spoken_s", 0.0) or 0.0)
        with self._cond:
            self._playback = None
            self._queue.finish(msg, completed)
            self._cond.notify_all()
        self._emit("end", msg, completed=completed, spoken_s=0.0 if failed else spoken)


def make_backend(speech: SpeechConfig, stream: IO[str] | None = None, *,
                 which: Callable[[str], str | None] = shutil.which,
                 env: dict[str, str] | None = None) -> Backend:
    """The backend ``speech.backend`` names, or the nearest one that works here.

    speechd falls back to espeak, espeak to text and espeak-to-wav to record, each time
    with one warning on stderr.

    Args:
        speech: the speech configuration.
        stream: where the text backend prints (default stdout).
        which: finds a program on PATH (injected in tests).
        env: the environment, for the speech-dispatcher socket (default ``os.environ``).

    Returns:
        The backend.
    """
    name = speech.backend
    out_dir = Path(speech.wav_dir) if speech.wav_dir else None
    if name == "speechd":
        path = socket_path(env)
        try:
            if path is None:
                raise OSError("XDG_RUNTIME_DIR is not set")
            return SpeechdBackend(path)
        except OSError as exc:
            log.warning("speech-dispatcher is not available (%s); using espeak-ng instead",
                        exc)
            name = "espeak"
    if name in ("espeak", "espeak-to-wav"):
        program = which("espeak-ng")
        if program is not None:
            return EspeakBackend(program) if name == "espeak" else WavBackend(out_dir, program)
        name = "text" if name == "espeak" else "record"
        log.warning("espeak-ng is not installed (apt-get install espeak-ng); using the %s "
                    "backend instead", name)
    if name == "record":
        return RecordBackend(out_dir)
    if name == "text":
        return TextBackend(stream if stream is not None else sys.stdout)
    return NoneBackend()


def make_speaker(config: Config, *, voice: VoiceProfile | str | None = None,
                 clock: Callable[[], float] = time.monotonic,
                 listener: Listener | None = None, stream: IO[str] | None = None,
                 backend: Backend | None = None) -> Speaker:
    """A :class:`Speaker` as the configuration says.

    Args:
        config: the merged configuration (``speech`` section).
        voice: a profile or its name; default ``speech.voice``. It speaks
            ``speech.language`` (see :meth:`VoiceProfile.for_language`).
        clock: monotonic seconds.
        listener: receives every :class:`SpeechEvent`.
        stream: where the text backend prints (default stdout).
        backend: use this backend instead of ``speech.backend``.

    Returns:
        The running speaker; ``close()`` it when done.

    Raises:
        ConfigError: the voice profile is unknown or invalid.
    """
    speech = config.speech
    profile = voice if isinstance(voice, VoiceProfile) else find_voice(speech, voice)
    chosen = backend if backend is not None else make_backend(speech, stream)
    return Speaker(chosen, profile.for_language(speech.language),
                   merge_window_s=speech.merge_window_s, clock=clock, listener=listener)
