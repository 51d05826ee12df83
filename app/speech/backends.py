"""Speech backends: what actually makes (or pretends to make) the sound.

A backend's :meth:`Backend.start` begins one utterance and returns a :class:`Playback`
at once; :meth:`Playback.wait` blocks until it ends and :meth:`Playback.cancel` cuts it off
immediately (for espeak-ng: kill the process). After ``wait``, :attr:`Playback.spoken_s` is
how long the listener actually heard it, from the backend's own timing (0 for text and none,
which voice nothing; the audio's length for the record and WAV backends; the process's run
for espeak-ng, 0 when it could not play; from speech-dispatcher's BEGIN to its END or CANCEL
event). The queue worker of
:class:`~app.speech.speaker.Speaker` is the only caller of ``start`` and ``wait``;
``cancel`` may come from any thread.
"""

from __future__ import annotations

import contextlib
import json
import logging
import re
import shutil
import subprocess
import tempfile
import threading
import time
import wave
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import IO, Protocol

from app.speech import earcons
from app.speech.voices import VoiceProfile

log = logging.getLogger("guidedog.speech")


@dataclass(frozen=True)
class Utterance:
    """One thing to say, as a backend sees it."""

    text: str
    priority: str
    voice: VoiceProfile
    seq: int = 0
    earcon: str = ""
    """A short sound to play before the text (:data:`app.speech.earcons.EARCONS`), or ""."""


class Playback(Protocol):
    """One utterance being spoken."""

    spoken_s: float
    """Seconds of it the listener heard, once :meth:`wait` has returned."""

    def wait(self) -> bool:
        """Block until it ends; return True when it ended by itself (was not cancelled)."""
        ...

    def cancel(self) -> None:
        """Cut it off now; :meth:`wait` then returns False. Safe to call twice."""
        ...


class Backend(Protocol):
    """Starts utterances."""

    name: str

    def start(self, utterance: Utterance) -> Playback:
        """Begin speaking; return at once."""
        ...

    def close(self) -> None:
        """Release what the backend holds (sockets, files)."""
        ...


class DonePlayback:
    """An utterance that is over as soon as it starts (text, none): nothing is voiced."""

    spoken_s = 0.0

    def wait(self) -> bool:
        """Returns True at once."""
        return True

    def cancel(self) -> None:
        """Nothing to cut off."""


class TimedPlayback:
    """An utterance that lasts ``duration_s`` of real time, without a busy loop.

    ``on_end(completed, played_s)`` is called once from :meth:`wait`.
    """

    def __init__(self, duration_s: float,
                 on_end: Callable[[bool, float], None] | None = None) -> None:
        self._duration = max(0.0, duration_s)
        self._cancelled = threading.Event()
        self._on_end = on_end
        self._started = time.monotonic()
        self._stopped_at: float | None = None
        self.spoken_s = 0.0

    def wait(self) -> bool:
        """Sleep on an event until the duration is over or :meth:`cancel` is called."""
        remaining = self._duration - (time.monotonic() - self._started)
        cancelled = self._cancelled.wait(max(0.0, remaining))
        played = (self._stopped_at or time.monotonic()) - self._started
        self.spoken_s = min(played, self._duration)
        if self._on_end is not None:
            self._on_end(not cancelled, min(played, self._duration))
            self._on_end = None
        return not cancelled

    def cancel(self) -> None:
        """Stop now."""
        if not self._cancelled.is_set():
            self._stopped_at = time.monotonic()
            self._cancelled.set()


class NoneBackend:
    """Says nothing at all."""

    name = "none"

    def start(self, utterance: Utterance) -> Playback:
        """Returns a finished playback."""
        return DonePlayback()

    def close(self) -> None:
        """Nothing to release."""


class TextBackend:
    """Prints each utterance as one line (for screen readers, logs and pipes)."""

    name = "text"

    def __init__(self, stream: IO[str]) -> None:
        """Print to ``stream``.

        Args:
            stream: where the lines go (the console passes stdout).
        """
        self._stream = stream

    def start(self, utterance: Utterance) -> Playback:
        """Print the text and flush."""
        with contextlib.suppress(BrokenPipeError, ValueError):  # a closed pipe or stream
            print(utterance.text, file=self._stream, flush=True)
        return DonePlayback()

    def close(self) -> None:
        """The stream belongs to the caller."""


class EspeakPlayback:
    """One espeak-ng process; cancelling kills it.

    espeak-ng exits 0 even when it cannot open the sound device, printing ``error: ...``;
    then nothing was heard: :meth:`wait` returns False and :attr:`spoken_s` is 0. Once that
    has happened, the backend knows the device is missing (``backend.no_sound``), so a later
    utterance cut off before espeak-ng could say so is not counted as heard either.
    """

    def __init__(self, proc: subprocess.Popen[bytes],
                 backend: EspeakBackend | None = None) -> None:
        self.proc = proc
        self._backend = backend
        self._cancelled = False
        self._started = time.monotonic()
        self.spoken_s = 0.0
        self.error = ""

    def wait(self) -> bool:
        """Wait for the process to exit; False when cut off or when it could not play."""
        self.proc.wait()
        took = time.monotonic() - self._started
        if self.proc.stderr is not None:
            with contextlib.suppress(OSError, ValueError):
                lines = self.proc.stderr.read().decode("utf-8", "replace").splitlines()
                self.error = next((ln for ln in lines if ln.startswith("error")), "")
                self.proc.stderr.close()
        if self._backend is not None:
            if self.error:
                self._backend.no_sound = self.error
            elif self._backend.no_sound and self._cancelled:
                self.error = self._backend.no_sound
        if self.error:
            return False
        self.spoken_s = took
        return not self._cancelled

    def cancel(self) -> None:
        """Kill the process (SIGKILL: audio stops at once) and reap it."""
        self._cancelled = True
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                self.proc.kill()
            self.proc.wait()


class EspeakBackend:
    """The espeak-ng program, one process per utterance, streaming to the sound device.

    With ``sink="pipe"`` the audio goes to a pipe nobody reads instead (as WAV on stdout),
    so the process stays busy as if it were playing: used by the bench, where there is no
    sound card.
    """

    name = "espeak"
    earcons = True
    """Plays an utterance's earcon first, as an SSML sound icon in its own audio stream."""

    def __init__(self, program: str = "espeak-ng", sink: str = "device") -> None:
        """Use ``program``.

        Args:
            program: the espeak-ng executable.
            sink: ``device`` (the sound card) or ``pipe`` (``--stdout`` to an unread pipe).
        """
        self.program = program
        self.sink = sink
        self.no_sound = ""
        """espeak-ng's error once it could not open the sound device ("" until then)."""
        self.earcon_files = earcons.EarconFiles()

    def command(self, voice: VoiceProfile, ssml: bool = False) -> list[str]:
        """The command line: text comes on stdin, so it is never taken for an option
        (``-m``: the text is SSML, for an earcon)."""
        out = ["--stdout"] if self.sink == "pipe" else []
        return [self.program, *voice.espeak_args(), "-z", *(["-m"] if ssml else []), *out,
                "--stdin"]

    def start(self, utterance: Utterance) -> Playback:
        """Start espeak-ng and hand it the text.

        Raises:
            OSError: espeak-ng could not be started.
        """
        stdout = subprocess.PIPE if self.sink == "pipe" else subprocess.DEVNULL
        stderr = subprocess.DEVNULL if self.sink == "pipe" else subprocess.PIPE
        text = espeak_text(utterance, self.earcon_files)
        proc = subprocess.Popen(self.command(utterance.voice, text != utterance.text),
                                stdin=subprocess.PIPE, stdout=stdout, stderr=stderr)
        assert proc.stdin is not None
        try:
            proc.stdin.write(text.encode("utf-8") + b"\n")
            proc.stdin.close()
        except BrokenPipeError:
            pass
        return EspeakPlayback(proc, self)

    def close(self) -> None:
        """Remove the earcons' temporary WAV files."""
        self.earcon_files.close()


def espeak_text(utterance: Utterance, files: earcons.EarconFiles) -> str:
    """What espeak-ng is given: the text, or SSML playing the utterance's earcon first."""
    if utterance.earcon not in earcons.EARCONS:
        return utterance.text
    return earcons.ssml(utterance.text, files.path(utterance.earcon))


@dataclass
class UtteranceRecord:
    """One utterance as the record backends log it (clock seconds)."""

    seq: int
    text: str
    priority: str
    voice: str
    start: float
    end: float | None = None
    interrupted: bool = False
    wav: str | None = None
    earcon: str = ""


def estimate_duration_s(text: str, rate_wpm: int) -> float:
    """How long ``text`` takes to say at ``rate_wpm`` (words, plus a little per comma)."""
    words = len(text.split())
    pauses = len(re.findall(r"[,.;:!?]", text))
    return words * 60.0 / rate_wpm + 0.1 * pauses


class RecordBackend:
    """Logs each utterance with its start and end times and whether it was interrupted.

    Each utterance lasts as long as it would take to say, in real time, so a later urgent
    warning can cut it off. Records are kept in :attr:`records` and, when ``out_dir`` is
    given, appended to ``out_dir/utterances.jsonl`` as they end.
    """

    name = "record"
    earcons = True
    """An earcon is recorded with the utterance and lasts its tone's length first."""

    def __init__(self, out_dir: Path | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        """Start with no records.

        Args:
            out_dir: where ``utterances.jsonl`` goes; None keeps records in memory only.
            clock: the times written into the records.
        """
        self.out_dir = out_dir
        self.records: list[UtteranceRecord] = []
        self._clock = clock
        self._lock = threading.Lock()
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)

    def start(self, utterance: Utterance) -> Playback:
        """Record the start; the playback lasts the estimated spoken length."""
        record = self._begin(utterance)
        return TimedPlayback(earcons.duration_s(utterance.earcon)
                             + estimate_duration_s(utterance.text, utterance.voice.rate),
                             lambda completed, _played: self._end(record, completed))

    def _begin(self, utterance: Utterance) -> UtteranceRecord:
        record = UtteranceRecord(utterance.seq, utterance.text, utterance.priority,
                                 utterance.voice.name, self._clock(), earcon=utterance.earcon)
        with self._lock:
            self.records.append(record)
        return record

    def _end(self, record: UtteranceRecord, completed: bool) -> None:
        record.end = self._clock()
        record.interrupted = not completed
        if self.out_dir is not None:
            with self._lock, (self.out_dir / "utterances.jsonl").open(
                    "a", encoding="utf-8") as f:
                f.write(json.dumps(asdict(record), ensure_ascii=False) + "\n")

    def close(self) -> None:
        """Records stay readable after closing."""


class WavBackend(RecordBackend):
    """``espeak-to-wav``: record, and write what would have been heard as WAV files.

    espeak-ng synthesises the whole utterance to a WAV file first (far faster than real
    time); the utterance then "plays" for the WAV's length in real time. One cut off is
    rewritten truncated at the moment of the interruption.
    """

    name = "espeak-to-wav"

    def __init__(self, out_dir: Path | None = None, program: str = "espeak-ng",
                 clock: Callable[[], float] = time.monotonic) -> None:
        """Write WAV files into ``out_dir``.

        Args:
            out_dir: folder for the WAV files and ``utterances.jsonl``; None makes a
                temporary folder (see :attr:`out_dir`).
            program: the espeak-ng executable.
            clock: the times written into the records.
        """
        #: a folder this backend made, removed again by :meth:`close`
        self.temporary = out_dir is None
        if out_dir is None:
            out_dir = Path(tempfile.mkdtemp(prefix="guidedog-wav-"))
            log.info("espeak-to-wav: writing WAV files to %s", out_dir)
        super().__init__(out_dir, clock)
        self.program = program
        self.earcon_files = earcons.EarconFiles()

    def close(self) -> None:
        """Records stay readable; a temporary folder of WAV files is removed (the WAVs are
        kept only in a folder that was given, ``speech.wav_dir``)."""
        if self.temporary and self.out_dir is not None:
            shutil.rmtree(self.out_dir, ignore_errors=True)
        self.earcon_files.close()

    def start(self, utterance: Utterance) -> Playback:
        """Synthesise to WAV, then play it for its length."""
        assert self.out_dir is not None
        slug = re.sub(r"[^a-z0-9]+", "-", utterance.text.lower()).strip("-")[:40] or "blank"
        path = self.out_dir / f"{utterance.seq:04d}-{utterance.priority}-{slug}.wav"
        text = espeak_text(utterance, self.earcon_files)
        ssml = ["-m"] if text != utterance.text else []
        subprocess.run([self.program, *utterance.voice.espeak_args(), "-z", *ssml, "-w",
                        str(path), "--stdin"], input=text.encode("utf-8"), check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with wave.open(str(path), "rb") as w:
            rate, frames = w.getframerate(), w.getnframes()
        record = self._begin(utterance)
        record.wav = str(path)

        def on_end(completed: bool, played_s: float) -> None:
            if not completed:
                _truncate_wav(path, int(played_s * rate))
            self._end(record, completed)

        return TimedPlayback(frames / rate, on_end)


def _truncate_wav(path: Path, frames: int) -> None:
    """Rewrite a WAV file keeping only its first ``frames`` frames."""
    with wave.open(str(path), "rb") as r:
        params = r.getparams()
        data = r.readframes(max(0, frames))
    with wave.open(str(path), "wb") as w:
        w.setparams(params)
        w.writeframes(data)
