"""Earcons: short generated tones said in place of a few words ("Top" when browsing wraps).

There is no recorded sound yet: each earcon is a sine tone with soft edges, generated the same
every time and written as a WAV file at espeak-ng's own sample rate (22,050 Hz, 16-bit mono),
so espeak-ng plays it in the utterance's own audio stream as an SSML sound icon
(``<audio src="..."/>`` with ``-m``): no other player is needed, the tone and the words that
follow are one utterance (cut off together, timed together), and the WAV backend writes both
into one file.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
import wave
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

SAMPLE_RATE = 22050
"""espeak-ng's sample rate: a sound icon at this rate is played as it is, not converted."""


@dataclass(frozen=True)
class Tone:
    """One earcon: a sine tone.

    Attributes:
        frequency_hz: the pitch.
        seconds: how long it sounds.
        level: amplitude, 0 to 1 of full scale.
        edge_s: the fade in and out, so it does not click.
    """

    frequency_hz: float
    seconds: float
    level: float = 0.4
    edge_s: float = 0.01


EARCONS: dict[str, Tone] = {
    "wrap": Tone(880.0, 0.08),
}
"""The earcons by name: ``wrap`` is said for "No next hazard. Top" (and "Bottom")."""


def samples(tone: Tone, rate: int = SAMPLE_RATE) -> np.ndarray:
    """The tone's 16-bit samples (the same every time)."""
    n = max(1, round(tone.seconds * rate))
    t = np.arange(n) / rate
    edge = max(tone.edge_s, 1.0 / rate)
    envelope = np.minimum(1.0, np.minimum(t, t[::-1]) / edge)
    wave_ = tone.level * np.sin(2.0 * np.pi * tone.frequency_hz * t) * envelope
    return np.round(wave_ * 32767.0).astype("<i2")


def write_wav(path: Path, tone: Tone, rate: int = SAMPLE_RATE) -> Path:
    """Write ``tone`` as a mono 16-bit WAV file; return ``path``."""
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(samples(tone, rate).tobytes())
    return path


def duration_s(name: str) -> float:
    """How long earcon ``name`` sounds (0 for an unknown name)."""
    tone = EARCONS.get(name)
    return tone.seconds if tone is not None else 0.0


def ssml(text: str, sound: Path) -> str:
    """``text`` as SSML for espeak-ng ``-m``, with ``sound`` played first."""
    return f"<speak><audio src={quoteattr(str(sound))}/>{escape(text)}</speak>"


class EarconFiles:
    """The earcons' WAV files, written on first use into a folder of their own.

    Args:
        folder: where to write them (None: a temporary folder, removed by :meth:`close`).
    """

    def __init__(self, folder: Path | None = None) -> None:
        self._folder = folder
        self._made = False
        self._lock = threading.Lock()

    def path(self, name: str) -> Path:
        """The WAV file of earcon ``name``.

        Raises:
            KeyError: no earcon has that name.
        """
        tone = EARCONS[name]
        with self._lock:
            if self._folder is None:
                self._folder = Path(tempfile.mkdtemp(prefix="guidedog-earcons-"))
                self._made = True
            path = self._folder / f"earcon-{name}.wav"
            if not path.exists():
                write_wav(path, tone)
            return path

    def close(self) -> None:
        """Remove the temporary folder (a folder that was given is left)."""
        with self._lock:
            if self._made and self._folder is not None:
                shutil.rmtree(self._folder, ignore_errors=True)
                self._folder, self._made = None, False


__all__ = ["EARCONS", "SAMPLE_RATE", "EarconFiles", "Tone", "duration_s", "samples", "ssml",
           "write_wav"]
