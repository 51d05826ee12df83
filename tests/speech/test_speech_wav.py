"""The real espeak-ng, writing WAV: an urgent warning cuts a long browse sentence short."""

from __future__ import annotations

import shutil
import subprocess
import threading
import wave
from pathlib import Path

import pytest

from app.speech.backends import WavBackend
from app.speech.speaker import Speaker, SpeechEvent
from app.speech.voices import VoiceProfile

ESPEAK = shutil.which("espeak-ng")
pytestmark = pytest.mark.skipif(ESPEAK is None, reason="espeak-ng is not installed")

LONG = ("Chair, 1 and a half metres, 2 o'clock. Table, 3 metres, 12 o'clock. Door, 4 metres, "
        "9 o'clock. Window, 5 metres, 10 o'clock. Bench, 6 metres, 3 o'clock.")
WARNING = "Step down, 1 metre, 12 o'clock"
VOICE = VoiceProfile("fast", rate=300)


def frames(path: str | Path) -> int:
    with wave.open(str(path), "rb") as w:
        return w.getnframes()


def test_an_urgent_warning_truncates_the_browse_wav_and_is_written_in_full(tmp_path):
    full = tmp_path / "full.wav"
    subprocess.run([ESPEAK, *VOICE.espeak_args(), "-z", "-w", str(full), LONG], check=True,
                   stderr=subprocess.DEVNULL)
    backend = WavBackend(tmp_path / "out", program=ESPEAK)
    started = threading.Event()

    def listen(event: SpeechEvent) -> None:
        if event.kind == "start" and event.priority == "browse":
            started.set()

    with Speaker(backend, VOICE, listener=listen) as speaker:
        speaker.say(LONG, "browse")
        assert started.wait(10.0)
        threading.Event().wait(0.3)  # let part of the sentence "play"
        speaker.say(WARNING, "urgent")
        assert speaker.wait_idle(20.0)
    browse, urgent = backend.records
    assert browse.interrupted and browse.priority == "browse"
    assert not urgent.interrupted and urgent.text == WARNING
    assert 0 < frames(browse.wav) < frames(full) // 2
    assert Path(urgent.wav).is_file() and frames(urgent.wav) > 0
    alone = tmp_path / "warning.wav"
    subprocess.run([ESPEAK, *VOICE.espeak_args(), "-z", "-w", str(alone), WARNING],
                   check=True, stderr=subprocess.DEVNULL)
    assert frames(urgent.wav) == frames(alone)
