"""Speech latency figures for ``guidedog bench`` (there is no sound card: audio goes to a pipe).

(a) request to audio: from the moment a message is handed to espeak-ng to the first byte of
    WAV it writes on ``--stdout``;
(b) urgent to silence: from an urgent warning's ``say`` to the moment the espeak-ng process
    speaking the interrupted browse sentence has been killed and reaped, through the real
    :class:`~app.speech.speaker.Speaker` and queue.
"""

from __future__ import annotations

import shutil
import statistics
import subprocess
import threading
import time
from typing import Any

from app.config import Config
from app.phrasing import Phraser
from app.speech.backends import EspeakBackend
from app.speech.speaker import SpeechEvent, make_speaker
from app.speech.voices import find_voice

TARGET_FIRST_AUDIO_MS = 30.0
TARGET_INTERRUPT_MS = 20.0


def _first_audio_ms(backend: EspeakBackend, config: Config, text: str) -> float:
    voice = find_voice(config.speech).for_language(config.speech.language)
    t0 = time.perf_counter()
    proc = subprocess.Popen(backend.command(voice), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    assert proc.stdin is not None and proc.stdout is not None
    proc.stdin.write(text.encode("utf-8") + b"\n")
    proc.stdin.close()
    proc.stdout.read(1)
    elapsed = (time.perf_counter() - t0) * 1000.0
    proc.kill()
    proc.wait()
    proc.stdout.close()
    return elapsed


def _interrupt_ms(backend: EspeakBackend, config: Config, long_text: str,
                  warning: str) -> float | None:
    started = threading.Event()

    def listen(event: SpeechEvent) -> None:
        if event.priority == "browse" and event.kind == "start":
            started.set()

    speaker = make_speaker(config, backend=backend, listener=listen)
    try:
        speaker.say(long_text, "browse")
        if not started.wait(5.0):
            return None
        time.sleep(0.05)  # espeak-ng fills its pipe and blocks, as if it were playing
        t0 = time.perf_counter()
        speaker.say(warning, "urgent")  # returns once the browse process is killed and reaped
        return (time.perf_counter() - t0) * 1000.0
    finally:
        speaker.close()


def speech_figures(config: Config, runs: int = 15) -> dict[str, Any]:
    """Median speech latencies with the real espeak-ng.

    Args:
        config: the configuration (voice and language of ``speech``).
        runs: how many times each figure is measured.

    Returns:
        ``first_audio_ms`` (a), ``interrupt_ms`` (b), their targets, whether each is met,
        ``runs``, ``output`` (where the audio went) and a ``note``; with ``available``
        False (and no figures) when espeak-ng is not installed.
    """
    program = shutil.which("espeak-ng")
    base: dict[str, Any] = {
        "target_first_audio_ms": TARGET_FIRST_AUDIO_MS,
        "target_interrupt_ms": TARGET_INTERRUPT_MS, "runs": runs,
        "output": "pipe (espeak-ng --stdout): no sound card, so audio goes to a pipe, "
                  "not a device; device buffering is not included"}
    if program is None:
        return {**base, "available": False, "note": "espeak-ng is not installed"}
    backend = EspeakBackend(program, sink="pipe")
    phraser = Phraser.from_config(config.speech)
    warning = phraser.hazard({"type": "step_down", "distance": 1.0, "bearing_deg": 0.0})
    long_text = ". ".join(phraser.object({"class": c, "distance": 1.0 + i, "bearing_deg": 30.0})
                          for i, c in enumerate(("chair", "table", "desk", "sofa", "cupboard",
                                                 "shelf", "bench", "box") * 3))
    first = [_first_audio_ms(backend, config, warning) for _ in range(runs)]
    cut = [ms for _ in range(runs)
           if (ms := _interrupt_ms(backend, config, long_text, warning)) is not None]
    a = statistics.median(first)
    b = statistics.median(cut) if cut else None
    return {**base, "available": True,
            "first_audio_ms": round(a, 2),
            "first_audio_ok": a < TARGET_FIRST_AUDIO_MS,
            "interrupt_ms": None if b is None else round(b, 2),
            "interrupt_ok": b is not None and b < TARGET_INTERRUPT_MS,
            "note": "(a) request to first WAV byte from espeak-ng on a pipe; (b) urgent "
                    "warning to the interrupted espeak-ng process killed and reaped"}
