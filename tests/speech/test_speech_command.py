"""`guidedog voices` and the bench figures."""

from __future__ import annotations

import shutil

import pytest

from app.cli import main
from app.config import load_config
from app.speech.bench import speech_figures


def test_voices_lists_each_profile_and_says_its_sample(capsys):
    assert main(["voices", "--speech", "text"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split(":")[0] for line in lines[::2]]
    assert {"default", "fast", "slow"} <= set(names)
    assert all(s.startswith(f"This is the {n} voice.") for n, s in zip(names, lines[1::2],
                                                                          strict=True))


def test_voices_with_voice_lists_only_that_one(capsys):
    assert main(["voices", "--speech", "text", "--voice", "fast"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("fast: voice en, 300 words per minute")
    assert len(out) == 2


def test_an_unknown_voice_is_an_input_error(capsys):
    assert main(["voices", "--speech", "none", "--voice", "nope"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "no such voice profile" in captured.err


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_speech_figures_measure_first_audio_and_interruption():
    figures = speech_figures(load_config(), runs=3)
    assert figures["available"] is True
    assert 0 < figures["first_audio_ms"] < 1000
    assert figures["interrupt_ms"] is not None and 0 < figures["interrupt_ms"] < 1000
    assert "pipe" in figures["output"]
