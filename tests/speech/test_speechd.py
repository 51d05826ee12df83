"""The SSIP client against a small fake speech-dispatcher on a Unix socket."""

from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest

from app.speech.backends import Utterance
from app.speech.speechd import SpeechdBackend, socket_path
from app.speech.voices import VoiceProfile


class FakeServer:
    """Answers SSIP commands; a message "ends" when the test says so or on CANCEL."""

    def __init__(self, path: Path) -> None:
        self.lines: list[str] = []
        self._listen = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._listen.bind(str(path))
        self._listen.listen(1)
        self.conn: socket.socket | None = None
        self._speaking: str | None = None
        self._next_id = 1
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def send(self, text: str) -> None:
        assert self.conn is not None
        try:
            self.conn.sendall(text.encode())
        except OSError:       # the client has closed: nothing more to tell it
            pass

    def end(self, code: str = "702", word: str = "END") -> None:
        msg_id, self._speaking = self._speaking, None
        self.send(f"{code}-{msg_id}\r\n{code}-1\r\n{code} {word}\r\n")

    def _serve(self) -> None:
        self.conn, _ = self._listen.accept()
        buf, data = b"", None
        while chunk := self.conn.recv(4096):
            buf += chunk
            while b"\r\n" in buf:
                raw, buf = buf.split(b"\r\n", 1)
                line = raw.decode()
                if data is not None:
                    if line == ".":
                        msg_id = str(self._next_id)
                        self._next_id += 1
                        self.lines.append("TEXT " + "\n".join(data))
                        data, self._speaking = None, msg_id
                        self.send(f"225-{msg_id}\r\n225 OK MESSAGE QUEUED\r\n")
                        self.send(f"701-{msg_id}\r\n701-1\r\n701 BEGIN\r\n")
                    else:
                        data.append(line)
                    continue
                self.lines.append(line)
                if line == "SPEAK":
                    data = []
                    self.send("230 OK RECEIVING DATA\r\n")
                elif line == "CANCEL self":
                    self.send("210 OK CANCELED\r\n")
                    if self._speaking:
                        self.end("703", "CANCELED")
                elif line == "QUIT":
                    self.send("231 HAPPY HACKING\r\n")
                else:
                    self.send("200 OK\r\n")


@pytest.fixture
def server(tmp_path):
    return FakeServer(tmp_path / "speechd.sock")


def test_socket_path_follows_the_environment(tmp_path):
    assert socket_path({"XDG_RUNTIME_DIR": "/run/user/7"}) == Path(
        "/run/user/7/speech-dispatcher/speechd.sock")
    assert socket_path({"SPEECHD_ADDRESS": "unix_socket:/tmp/s.sock"}) == Path("/tmp/s.sock")
    assert socket_path({}) is None


def test_priorities_speech_end_and_cancel(server, tmp_path):
    backend = SpeechdBackend(tmp_path / "speechd.sock")
    try:
        voice = VoiceProfile("default")
        urgent = backend.start(Utterance("Step down, 1 metre, 12 o'clock", "urgent", voice))
        assert "SET self PRIORITY important" in server.lines
        assert "TEXT Step down, 1 metre, 12 o'clock" in server.lines
        server.end()
        assert urgent.wait() is True
        browse = backend.start(Utterance(".starts with a dot", "browse", voice))
        assert server.lines[-1] == "TEXT ..starts with a dot"
        assert "SET self PRIORITY text" in server.lines
        browse.cancel()
        assert browse.wait() is False
        assert "CANCEL self" in server.lines
    finally:
        backend.close()
    assert server.lines[0].startswith("SET self CLIENT_NAME ") and "guidedog" in server.lines[0]


def test_no_server_raises_oserror(tmp_path):
    with pytest.raises(OSError):
        SpeechdBackend(tmp_path / "absent.sock")
