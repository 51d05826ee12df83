"""Earcons: a generated tone, played by espeak-ng itself before the words, or not at all."""

from __future__ import annotations

import shutil
import wave
from pathlib import Path

import numpy as np
import pytest

from app.speech import earcons
from app.speech.backends import (
    EspeakBackend,
    RecordBackend,
    TextBackend,
    Utterance,
    WavBackend,
    estimate_duration_s,
)
from app.speech.speaker import Speaker
from app.speech.speechd import SpeechdBackend
from app.speech.voices import VoiceProfile

ESPEAK = shutil.which("espeak-ng")
VOICE = VoiceProfile("fast", rate=300)


def read(path: Path) -> tuple[np.ndarray, int]:
    with wave.open(str(path), "rb") as w:
        return np.frombuffer(w.readframes(w.getnframes()), "<i2").astype(float), \
            w.getframerate()


def level_at(x: np.ndarray, rate: int, hz: float, start_s: float, length_s: float) -> float:
    """How strong ``hz`` is in the window (mean amplitude of that frequency)."""
    i, n = round(start_s * rate), round(length_s * rate)
    seg = x[i:i + n]
    t = np.arange(len(seg)) / rate
    return float(abs(np.dot(seg, np.exp(-2j * np.pi * hz * t))) / max(1, len(seg)))


def test_the_wrap_tone_is_short_soft_edged_and_the_same_every_time(tmp_path):
    tone = earcons.EARCONS["wrap"]
    a = earcons.samples(tone)
    assert np.array_equal(a, earcons.samples(tone))
    assert len(a) == round(tone.seconds * earcons.SAMPLE_RATE) and tone.seconds <= 0.1
    assert abs(int(a[0])) < 200 and abs(int(a[-1])) < 200  # faded in and out: no click
    assert 0.3 * 32767 < np.abs(a).max() <= 0.4 * 32767 + 1
    x, rate = read(earcons.write_wav(tmp_path / "t.wav", tone))
    assert rate == 22050 and level_at(x, rate, 880, 0.02, 0.04) > 20 * level_at(
        x, rate, 440, 0.02, 0.04)


def test_the_ssml_escapes_the_text_and_names_the_sound():
    text = earcons.ssml('Chair & "table" <2 metres>', Path("/tmp/a b/earcon-wrap.wav"))
    assert text == ('<speak><audio src="/tmp/a b/earcon-wrap.wav"/>Chair &amp; "table" '
                    '&lt;2 metres&gt;</speak>')


def test_earcon_files_are_written_once_and_removed_with_their_folder():
    files = earcons.EarconFiles()
    path = files.path("wrap")
    assert path.exists() and files.path("wrap") == path
    files.close()
    assert not path.parent.exists()
    with pytest.raises(KeyError):
        earcons.EarconFiles().path("nothing")


@pytest.mark.skipif(ESPEAK is None, reason="espeak-ng is not installed")
def test_espeak_plays_the_tone_first_in_the_same_wav(tmp_path):
    backend = WavBackend(tmp_path / "out", program=ESPEAK)
    try:
        plain = backend.start(Utterance("Stairs down, 1 of 2", "browse", VOICE, 1))
        plain.wait()
        cued = backend.start(Utterance("Stairs down, 1 of 2", "browse", VOICE, 2, "wrap"))
        cued.wait()
    finally:
        backend.close()
    first, second = backend.records
    assert second.earcon == "wrap" and first.earcon == ""
    x, rate = read(Path(second.wav or ""))
    y, _ = read(Path(first.wav or ""))
    assert len(x) > len(y) + 0.06 * rate            # the tone adds its length
    assert level_at(x, rate, 880, 0.02, 0.04) > 3 * level_at(y, rate, 880, 0.02, 0.04)
    assert cued.spoken_s > plain.spoken_s


def test_espeak_gets_ssml_only_with_an_earcon():
    backend = EspeakBackend("espeak-ng")
    assert "-m" not in backend.command(VOICE) and "-m" in backend.command(VOICE, ssml=True)
    backend.close()


def test_the_speaker_passes_earcons_only_to_backends_that_play_them(tmp_path):
    record = RecordBackend()
    with Speaker(record, VOICE) as speaker:
        assert speaker.plays_earcons
        speaker.say("Door, 1 of 2", "browse", earcon="wrap")
        assert speaker.wait_idle(5.0)
    (r,) = record.records
    assert r.earcon == "wrap" and r.text == "Door, 1 of 2"
    assert r.end is not None and r.end - r.start >= earcons.duration_s("wrap") + \
        estimate_duration_s("Door, 1 of 2", VOICE.rate) - 0.01
    assert not getattr(TextBackend, "earcons", False)
    assert not getattr(SpeechdBackend, "earcons", False)
