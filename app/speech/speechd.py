"""speech-dispatcher through its SSIP socket (speechd ``doc/ssip.texi``).

Talking through the same server as the user's screen reader (Orca) lets the server arbitrate
between the two with SSIP priorities: an urgent warning is sent as ``important``, which
speech-dispatcher says at once and never interrupts. Only the standard library is used.
"""

from __future__ import annotations

import contextlib
import os
import queue
import socket
import threading
import time
from pathlib import Path

from app.speech.backends import Utterance
from app.speech.voices import VoiceProfile

# guidedog priority -> SSIP priority (accessibility.md §3.2, "suggested mapping").
SSIP_PRIORITY = {"urgent": "important", "warning": "message", "info": "message",
                 "browse": "text", "progress": "progress"}
_EVENTS = {"701": None, "702": True, "703": False}  # BEGIN, END, CANCELED -> completed


def socket_path(env: dict[str, str] | None = None) -> Path | None:
    """Where the speech-dispatcher socket is: ``SPEECHD_ADDRESS=unix_socket:PATH`` or
    ``$XDG_RUNTIME_DIR/speech-dispatcher/speechd.sock``; None when neither is set."""
    env = dict(os.environ) if env is None else env
    address = env.get("SPEECHD_ADDRESS", "")
    if address.startswith("unix_socket:"):
        return Path(address.split(":", 1)[1])
    runtime = env.get("XDG_RUNTIME_DIR")
    return Path(runtime) / "speech-dispatcher" / "speechd.sock" if runtime else None


class SpeechdPlayback:
    """One message queued in speech-dispatcher; ends with its END or CANCELED event."""

    def __init__(self, backend: SpeechdBackend, msg_id: str) -> None:
        self._backend = backend
        self.msg_id = msg_id
        self.done = threading.Event()
        self.completed = False
        self.began: float | None = None
        """When the server said BEGIN (monotonic seconds); None until it does."""
        self.spoken_s = 0.0
        """From BEGIN to END or CANCEL: how long the server spoke it."""

    def wait(self) -> bool:
        """Wait for the server's END (True) or CANCELED (False) event."""
        self.done.wait()
        return self.completed

    def cancel(self) -> None:
        """``CANCEL self``: this client's speech stops, the screen reader's does not."""
        if not self.done.is_set():
            with contextlib.suppress(OSError):
                self._backend.command("CANCEL self")


class SpeechdBackend:
    """SSIP client: one connection, a reader thread for replies and events."""

    name = "speechd"

    def __init__(self, path: Path, timeout_s: float = 2.0) -> None:
        """Connect and introduce ourselves.

        Args:
            path: the server's Unix socket.
            timeout_s: how long to wait for a reply.

        Raises:
            OSError: no server answers there.
        """
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(timeout_s)
        self._sock.connect(str(path))
        self._sock.settimeout(None)
        self._timeout = timeout_s
        self._replies: queue.Queue[list[str] | None] = queue.Queue()
        self._send_lock = threading.Lock()
        self._state = threading.Lock()
        self._playing: dict[str, SpeechdPlayback] = {}
        self._ended: dict[str, tuple[bool, float]] = {}
        self._begun: dict[str, float] = {}
        self._reader = threading.Thread(target=self._read, name="guidedog-ssip", daemon=True)
        self._reader.start()
        user = os.environ.get("USER") or os.environ.get("LOGNAME") or "user"
        self.command(f"SET self CLIENT_NAME {user}:guidedog:main")
        self.command("SET self NOTIFICATION all on")

    def command(self, *lines: str) -> list[str]:
        """Send one command (or a SPEAK data block) and return the server's reply lines.

        Raises:
            OSError: the server went away, did not answer, or refused the command.
        """
        with self._send_lock:
            self._sock.sendall("".join(f"{line}\r\n" for line in lines).encode("utf-8"))
            try:
                reply = self._replies.get(timeout=self._timeout)
            except queue.Empty:
                raise OSError(f"speech-dispatcher did not answer {lines[0]!r}") from None
        if reply is None:
            raise OSError("speech-dispatcher closed the connection")
        if reply[-1][:1] not in ("1", "2"):
            raise OSError(f"speech-dispatcher refused {lines[0]!r}: {reply[-1]}")
        return reply

    def _read(self) -> None:
        buf = b""
        lines: list[str] = []
        try:
            while chunk := self._sock.recv(4096):
                buf += chunk
                while b"\r\n" in buf:
                    raw, buf = buf.split(b"\r\n", 1)
                    line = raw.decode("utf-8", "replace")
                    lines.append(line)
                    if len(line) >= 4 and line[3] == "-":
                        continue
                    if line[:3] in _EVENTS:
                        self._event(line[:3], lines)
                    elif not line.startswith("7"):
                        self._replies.put(lines)
                    lines = []
        except OSError:
            pass
        self._replies.put(None)
        with self._state:
            for playback in self._playing.values():
                playback.done.set()
            self._playing.clear()

    def _event(self, code: str, lines: list[str]) -> None:
        completed = _EVENTS[code]
        if len(lines) < 2:
            return
        msg_id = lines[0][4:]
        now = time.monotonic()
        with self._state:
            if completed is None:
                self._begun[msg_id] = now
                if msg_id in self._playing:
                    self._playing[msg_id].began = now
                return
            began = self._begun.pop(msg_id, None)
            playback = self._playing.pop(msg_id, None)
            if playback is None:
                self._ended[msg_id] = (completed, 0.0 if began is None else now - began)
                return
        playback.spoken_s = 0.0 if began is None else now - began
        playback.completed = completed
        playback.done.set()

    def start(self, utterance: Utterance) -> SpeechdPlayback:
        """Set priority, voice and language, then SPEAK.

        Raises:
            OSError: the server went away or refused.
        """
        voice: VoiceProfile = utterance.voice
        self.command(f"SET self PRIORITY {SSIP_PRIORITY.get(utterance.priority, 'text')}")
        self.command(f"SET self LANGUAGE {voice.language}")
        self.command(f"SET self RATE {max(-100, min(100, round((voice.rate - 175) / 2.75)))}")
        self.command("SPEAK")
        text = [("." + line if line.startswith(".") else line)
                for line in utterance.text.splitlines() or [""]]
        reply = self.command(*text, ".")
        msg_id = reply[0][4:] if len(reply) > 1 else ""
        playback = SpeechdPlayback(self, msg_id)
        with self._state:
            if msg_id in self._ended:
                playback.completed, playback.spoken_s = self._ended.pop(msg_id)
                playback.done.set()
            else:
                playback.began = self._begun.get(msg_id)
                self._playing[msg_id] = playback
        return playback

    def close(self) -> None:
        """Say QUIT and close the socket."""
        with contextlib.suppress(OSError):
            self._sock.sendall(b"QUIT\r\n")
        with contextlib.suppress(OSError):
            self._sock.shutdown(socket.SHUT_RDWR)
        self._sock.close()
        self._reader.join(timeout=1.0)
