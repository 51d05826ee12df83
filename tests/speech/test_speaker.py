"""The Speaker over a fake backend whose utterances end when the test says so."""

from __future__ import annotations

import io
import logging
import threading

import pytest

from app.config import load_config
from app.speech.backends import (
    EspeakBackend,
    NoneBackend,
    RecordBackend,
    TextBackend,
    Utterance,
    WavBackend,
    estimate_duration_s,
)
from app.speech.speaker import Speaker, SpeechEvent, make_backend, make_speaker
from app.speech.voices import VoiceProfile

WAIT = 5.0  # generous: a 2-core CI machine


class FakePlayback:
    def __init__(self, utterance: Utterance) -> None:
        self.utterance = utterance
        self.ended = threading.Event()
        self.cancelled = False

    def wait(self) -> bool:
        self.ended.wait()
        return not self.cancelled

    def cancel(self) -> None:
        self.cancelled = True
        self.ended.set()

    def finish(self) -> None:
        self.ended.set()


class FakeBackend:
    name = "fake"

    def __init__(self, fail_on: str | None = None) -> None:
        self.started: list[FakePlayback] = []
        self._cond = threading.Condition()
        self.closed = False
        self.fail_on = fail_on

    def start(self, utterance: Utterance) -> FakePlayback:
        if utterance.text == self.fail_on:
            raise OSError("synthesiser gone")
        playback = FakePlayback(utterance)
        with self._cond:
            self.started.append(playback)
            self._cond.notify_all()
        return playback

    def nth(self, n: int) -> FakePlayback:
        with self._cond:
            assert self._cond.wait_for(lambda: len(self.started) > n, WAIT)
            return self.started[n]

    def close(self) -> None:
        self.closed = True


VOICE = VoiceProfile("test")


@pytest.fixture
def events() -> list[SpeechEvent]:
    return []


@pytest.fixture
def backend() -> FakeBackend:
    return FakeBackend()


@pytest.fixture
def speaker(backend, events):
    s = Speaker(backend, VOICE, listener=events.append)
    yield s
    s.close()


def test_an_urgent_warning_cuts_off_browse_at_once_and_speaks_next(speaker, backend, events):
    speaker.say("Chair, 1 metre, 12 o'clock, 3 of 7", "browse")
    first = backend.nth(0)
    speaker.say("Step down, 1 metre, 12 o'clock", "urgent")
    assert first.cancelled  # cut off inside say(), from the caller's thread
    second = backend.nth(1)
    assert second.utterance.text == "Step down, 1 metre, 12 o'clock"
    assert second.utterance.priority == "urgent"
    second.finish()
    assert speaker.wait_idle(WAIT)
    ends = [(e.text, e.completed) for e in events if e.kind == "end"]
    assert ends == [("Chair, 1 metre, 12 o'clock, 3 of 7", False),
                    ("Step down, 1 metre, 12 o'clock", True)]


def test_queued_messages_speak_in_turn(speaker, backend):
    speaker.say("Scan done: 1 hazard", "info")
    backend.nth(0)
    speaker.say("No floor found", "info")
    backend.nth(0).finish()
    assert backend.nth(1).utterance.text == "No floor found"
    backend.nth(1).finish()
    assert speaker.wait_idle(WAIT)


def test_merged_and_dropped_messages_are_reported(speaker, backend, events):
    speaker.say("Scan done", "info")
    backend.nth(0)
    assert speaker.say("Step up", "warning")
    assert not speaker.say("Step up", "warning")
    speaker.say("Drop-off", "urgent")
    kinds = [(e.kind, e.text, e.reason) for e in events if e.kind in ("merged", "dropped")]
    assert kinds == [("merged", "Step up", ""), ("dropped", "Step up", "cleared")]


def test_stop_silences_and_forgets_the_queue(speaker, backend):
    speaker.say("one", "info")
    first = backend.nth(0)
    speaker.say("two", "info")
    speaker.stop()
    assert first.cancelled
    assert speaker.wait_idle(WAIT)
    assert len(backend.started) == 1


def test_a_failing_backend_does_not_stop_the_speaker(backend, events):
    failing = FakeBackend(fail_on="boom")
    with Speaker(failing, VOICE, listener=events.append) as s:
        s.say("boom", "info")
        s.say("after", "info")
        failing.nth(0).finish()
        assert s.wait_idle(WAIT)
    assert [e.completed for e in events if e.kind == "end"] == [False, True]


def test_close_ends_the_worker_and_closes_the_backend(backend):
    s = Speaker(backend, VOICE)
    s.say("long", "info")
    playback = backend.nth(0)
    s.close()
    assert playback.cancelled and backend.closed
    assert not s._thread.is_alive()
    assert not s.say("after close")


def test_set_voice_applies_to_the_next_utterance(speaker, backend):
    fast = VoiceProfile("fast", rate=300)
    speaker.set_voice(fast)
    speaker.say("hello", "browse")
    assert backend.nth(0).utterance.voice == fast


def _speech(**over):
    return load_config(overrides={"speech": over}).speech


def test_backends_are_chosen_by_config(tmp_path):
    found = lambda name: "/usr/bin/espeak-ng"  # noqa: E731
    assert isinstance(make_backend(_speech(backend="espeak"), which=found), EspeakBackend)
    wav = make_backend(_speech(backend="espeak-to-wav", wav_dir=str(tmp_path)), which=found)
    assert isinstance(wav, WavBackend) and wav.out_dir == tmp_path
    assert isinstance(make_backend(_speech(backend="record")), RecordBackend)
    assert isinstance(make_backend(_speech(backend="text")), TextBackend)
    assert isinstance(make_backend(_speech(backend="none")), NoneBackend)


def test_without_espeak_ng_it_says_so_once_and_falls_back(caplog):
    missing = lambda name: None  # noqa: E731
    with caplog.at_level(logging.WARNING, logger="guidedog.speech"):
        assert isinstance(make_backend(_speech(backend="espeak"), which=missing), TextBackend)
    assert [r.getMessage() for r in caplog.records if "espeak-ng is not installed" in
            r.getMessage()] != []
    assert len(caplog.records) == 1
    caplog.clear()
    assert isinstance(make_backend(_speech(backend="espeak-to-wav"), which=missing),
                      RecordBackend)


def test_without_speech_dispatcher_it_says_so_and_falls_back(caplog, tmp_path):
    env = {"XDG_RUNTIME_DIR": str(tmp_path)}  # no socket there
    found = lambda name: "/usr/bin/espeak-ng"  # noqa: E731
    with caplog.at_level(logging.WARNING, logger="guidedog.speech"):
        backend = make_backend(_speech(backend="speechd"), which=found, env=env)
        assert isinstance(backend, EspeakBackend)
        assert isinstance(make_backend(_speech(backend="speechd"), which=found, env={}),
                          EspeakBackend)
    assert len(caplog.records) == 2
    assert all("speech-dispatcher is not available" in r.getMessage() for r in caplog.records)


def test_text_backend_prints_each_utterance():
    out = io.StringIO()
    config = load_config(overrides={"speech": {"backend": "text"}})
    with make_speaker(config, stream=out) as s:
        s.say("Scan done: 2 hazards, 4 walls, 2 doors, 6 objects", "info")
        s.say("No floor found", "info")
        assert s.wait_idle(WAIT)
    assert out.getvalue().splitlines() == ["Scan done: 2 hazards, 4 walls, 2 doors, 6 objects",
                                           "No floor found"]


def test_make_speaker_speaks_the_configured_language_and_voice():
    config = load_config(overrides={"speech": {"backend": "none", "language": "es",
                                               "voice": "slow"}})
    with make_speaker(config) as s:
        assert s.voice.name == "slow" and s.voice.voice == "es" and s.voice.rate == 130
    with make_speaker(config, voice="fast") as s:
        assert s.voice.rate == 300


def test_record_backend_logs_times_and_interruptions(tmp_path):
    recorder = RecordBackend(tmp_path)
    started = threading.Event()
    with Speaker(recorder, VOICE, listener=lambda e: e.kind == "start" and started.set()) as s:
        s.say("a long browse sentence with very many words in it " * 4, "browse")
        assert started.wait(WAIT)
        s.say("Step down", "urgent")
        assert s.wait_idle(WAIT)
    first, second = recorder.records
    assert first.interrupted and not second.interrupted
    assert first.end is not None and first.start <= first.end <= second.start
    assert second.end is not None and second.end >= second.start
    lines = (tmp_path / "utterances.jsonl").read_text().splitlines()
    assert len(lines) == 2 and '"interrupted": true' in lines[0]


def _ends(backend, *texts) -> list[SpeechEvent]:
    events: list[SpeechEvent] = []
    with Speaker(backend, VOICE, listener=events.append) as s:
        for text in texts:
            s.say(text, "info")
        assert s.wait_idle(WAIT)
    return [e for e in events if e.kind == "end"]


def test_heard_time_is_the_backend_s_own_timing():
    # text voices nothing: printed in full, heard for 0 seconds
    (end,) = _ends(TextBackend(io.StringIO()), "No floor found")
    assert end.completed is True and end.spoken_s == 0.0
    # the record backend lasts as long as the words take to say, and says so
    recorder = RecordBackend()
    (end,) = _ends(recorder, "Step down")
    assert end.completed is True
    assert end.spoken_s == pytest.approx(estimate_duration_s("Step down", VOICE.rate))


def _program(tmp_path, name: str, body: str) -> str:
    path = tmp_path / name
    path.write_text("#!/bin/sh\ncat > /dev/null\n" + body + "\n")
    path.chmod(0o755)
    return str(path)


def test_espeak_that_cannot_open_the_sound_device_was_not_heard(tmp_path, caplog):
    # espeak-ng exits 0 without a sound card, printing "error: ..." on stderr
    mute = _program(tmp_path, "mute", 'echo "error: No such file or directory" >&2')
    with caplog.at_level(logging.WARNING, logger="guidedog.speech"):
        first, second = _ends(EspeakBackend(mute), "Step down", "Wall")
    assert first.completed is False and first.spoken_s == 0.0
    assert second.completed is False and second.spoken_s == 0.0
    notes = [r.getMessage() for r in caplog.records if "could not play" in r.getMessage()]
    assert len(notes) == 1 and "No such file or directory" in notes[0]
    # ALSA's own chatter without espeak's error line is not a failure; the run is the timing
    talks = _program(tmp_path, "talks", 'echo "ALSA lib pcm.c: warning" >&2; sleep 0.3')
    (end,) = _ends(EspeakBackend(talks), "Step down")
    assert end.completed is True and end.spoken_s >= 0.3


def test_once_espeak_has_no_sound_device_a_cut_off_utterance_was_not_heard(tmp_path):
    slow_mute = _program(tmp_path, "slow_mute",
                         'sleep 0.3; echo "error: No such file or directory" >&2')
    backend = EspeakBackend(slow_mute)
    first = backend.start(Utterance("Step down", "info", VOICE))
    assert first.wait() is False and first.spoken_s == 0.0
    assert backend.no_sound.startswith("error")
    second = backend.start(Utterance("Wall", "browse", VOICE))
    second.cancel()                    # killed before espeak-ng could print its error
    assert second.wait() is False and second.spoken_s == 0.0
