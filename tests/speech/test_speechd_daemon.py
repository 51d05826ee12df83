"""The speechd backend against the real speech-dispatcher daemon (Debian ``speech-dispatcher``).

The test starts its own daemon: a private configuration, home, runtime folder and Unix socket
under ``tmp_path``, so the user's own speech-dispatcher (and screen reader) is never touched.
Its only output module is ``sd_generic`` writing each message to a file and taking a fixed
time to "say" it, with the audio going to libao's null driver: no sound card is needed, and
what was said, in which order and for how long comes from the daemon itself. When the daemon
is not installed or cannot start, the tests are skipped with the reason.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from app.speech.backends import Utterance
from app.speech.speaker import Speaker
from app.speech.speechd import SpeechdBackend
from app.speech.voices import VoiceProfile

SAY_S = 0.6
"""How long the file output module takes to say one message."""
LONG_S = 20
"""... and one starting "Long": a message that is cut off long before its end."""
MODULES = Path("/usr/lib/speech-dispatcher-modules")


class Daemon:
    """A private speech-dispatcher; ``spoken`` reads what its output module said."""

    def __init__(self, root: Path) -> None:
        conf = root / "conf"
        (conf / "modules").mkdir(parents=True)
        (root / "log").mkdir()
        self.root = root
        self.socket = root / "speechd.sock"
        self.out = root / "spoken.txt"
        (conf / "speechd.conf").write_text(
            f'LogLevel 3\nLogDir "{root}/log"\nAudioOutputMethod "libao"\n'
            'AddModule "file" "sd_generic" "file.conf"\nDefaultModule file\n'
            'LanguageDefaultModule "en" "file"\nLanguageDefaultModule "es" "file"\n',
            encoding="utf-8")
        (conf / "modules" / "file.conf").write_text(
            f'GenericExecuteSynth "echo \\\'$DATA\\\' >> {self.out}; case \\\'$DATA\\\' in '
            f'Long*) sleep {LONG_S};; *) sleep {SAY_S};; esac"\n'
            'AddVoice "en" "MALE1" "en"\nAddVoice "es" "MALE1" "es"\n', encoding="utf-8")
        (root / ".libao").write_text("default_driver=null\n", encoding="utf-8")
        env = {**os.environ, "HOME": str(root), "XDG_RUNTIME_DIR": str(root),
               "XDG_CONFIG_HOME": str(root / "config")}
        self.proc = subprocess.Popen(
            ["speech-dispatcher", "--run-single", "--timeout", "0", "--config-dir", str(conf),
             "--communication-method", "unix_socket", "--socket-path", str(self.socket),
             "--pid-file", str(root / "speechd.pid"), "--log-dir", str(root / "log")],
            env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)

    def ready(self, timeout_s: float = 10.0) -> bool:
        """Wait until the socket answers (or the daemon has exited)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.proc.poll() is None:
            if self.socket.exists():
                return True
            time.sleep(0.05)
        return False

    def why_not(self) -> str:
        log = self.root / "log" / "speech-dispatcher.log"
        lines = log.read_text(errors="replace").splitlines() if log.exists() else []
        errors = [ln for ln in lines if "rror" in ln] or lines[-1:] or ["no log"]
        return errors[-1].strip()

    def spoken(self) -> list[str]:
        return self.out.read_text(encoding="utf-8").splitlines() if self.out.exists() else []

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def daemon(tmp_path):
    if shutil.which("speech-dispatcher") is None or not (MODULES / "sd_generic").exists():
        pytest.skip("speech-dispatcher is not installed (apt-get install speech-dispatcher); "
                    "the speechd backend is tested against a fake server only")
    d = Daemon(tmp_path)
    try:
        if not d.ready():
            pytest.skip(f"speech-dispatcher did not start here: {d.why_not()}")
        yield d
    finally:
        d.stop()


@pytest.fixture
def backend(daemon):
    b = SpeechdBackend(daemon.socket, timeout_s=5.0)
    yield b
    b.close()


VOICE = VoiceProfile("default")


def say(backend: SpeechdBackend, text: str, priority: str):
    playback = backend.start(Utterance(text, priority, VOICE))
    playback.text = text
    return playback


def test_a_message_is_spoken_to_its_end_with_the_daemon_s_timing(daemon, backend):
    playback = say(backend, "Step down, 1 metre, 12 o'clock", "urgent")
    assert playback.wait() is True
    assert daemon.spoken() == ["Step down, 1 metre, 12 o'clock"]
    # BEGIN to END as the daemon reported them: about the module's time to say it
    assert SAY_S * 0.8 <= playback.spoken_s <= SAY_S * 20


def test_an_urgent_warning_cuts_off_browsing_and_is_never_cut(daemon, backend):
    browse = say(backend, "Long list: Chair, 2 metres, 3 o'clock", "browse")   # SSIP text
    assert wait_until(lambda: speaking(daemon, browse))
    urgent = say(backend, "Drop-off, 1 metre, 12 o'clock", "urgent")  # SSIP important
    assert urgent.wait() is True
    assert browse.wait() is False                  # CANCELED by the server
    assert browse.spoken_s < SAY_S
    assert daemon.spoken() == ["Long list: Chair, 2 metres, 3 o'clock",
                               "Drop-off, 1 metre, 12 o'clock"]


def test_information_waits_for_nothing_but_browsing_waits_for_information(daemon, backend):
    info = say(backend, "Scan done: 2 hazards", "info")               # SSIP message
    assert wait_until(lambda: speaking(daemon, info))
    browse = say(backend, "Wall, 3 metres, 9 o'clock", "browse")
    assert info.wait() is True and browse.wait() is True              # queued after it
    progress = say(backend, "Long scan, 50 percent", "progress")      # SSIP progress
    assert wait_until(lambda: speaking(daemon, progress))
    warning = say(backend, "Step up, 2 metres, 12 o'clock", "warning")
    assert warning.wait() is True
    assert progress.wait() is False                # progress gives way to a message
    assert daemon.spoken() == ["Scan done: 2 hazards", "Wall, 3 metres, 9 o'clock",
                               "Long scan, 50 percent", "Step up, 2 metres, 12 o'clock"]


def test_cancel_stops_only_this_client(daemon, backend):
    other = SpeechdBackend(daemon.socket, timeout_s=5.0)      # stands for the screen reader
    try:
        ours = say(backend, "Long list: Door, 4 metres, 10 o'clock", "browse")
        assert wait_until(lambda: speaking(daemon, ours))
        ours.cancel()
        assert ours.wait() is False
        theirs = say(other, "Screen reader line", "info")
        assert theirs.wait() is True
    finally:
        other.close()


def test_the_speaker_reports_heard_time_through_the_daemon(daemon):
    events = []
    speaker = Speaker(SpeechdBackend(daemon.socket, timeout_s=5.0), VOICE,
                      listener=events.append)
    try:
        speaker.say("Stairs down, 2 metres, 12 o'clock", "urgent")
        assert speaker.wait_idle(10)
    finally:
        speaker.close()
    end = next(e for e in events if e.kind == "end")
    assert end.completed is True and SAY_S * 0.8 <= end.spoken_s <= SAY_S * 20
    assert daemon.spoken() == ["Stairs down, 2 metres, 12 o'clock"]


def speaking(daemon: Daemon, playback) -> bool:
    """The daemon said BEGIN and its output module has started on the message."""
    return playback.began is not None and bool(daemon.spoken()) and \
        daemon.spoken()[-1] == playback.text


def wait_until(condition, timeout_s: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False
