"""The console in a real terminal (tmux): plain lines, no box drawing, no escape debris."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from app.config import ROOT

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")

BOX = re.compile("[\u2500-\u257f]")
DEBRIS = re.compile(r"\x1b|\^\[|\[\?\d+[hl]|\[\d+;\d+R|\[\d*[ABCDJKm]")


def _tmux(socket: str, *args: str) -> str:
    return subprocess.run(["tmux", "-L", socket, *args], capture_output=True, text=True,
                          timeout=20, check=False).stdout


def _screen(socket: str) -> str:
    return _tmux(socket, "capture-pane", "-p", "-J", "-S", "-", "-t", "guidedog")


def _wait(socket: str, text: str, timeout: float = 60.0) -> str:
    end = time.monotonic() + timeout
    screen = ""
    while time.monotonic() < end:
        screen = _screen(socket)
        if text in screen:
            return screen
        time.sleep(0.2)
    raise AssertionError(f"{text!r} never appeared; the screen was:\n{screen}")


def test_the_console_in_a_real_terminal(tmp_path: Path):
    socket = f"guidedog-test-{os.getpid()}"
    log = tmp_path / "session.jsonl"
    command = (f"cd {ROOT} && NO_COLOR=1 .venv/bin/python -m app browse "
               f"scenes/seminar_room.yaml --speech text --log {log}; sleep 120")
    try:
        subprocess.run(["tmux", "-L", socket, "-f", "/dev/null", "new-session", "-d", "-s",
                        "guidedog", "-x", "120", "-y", "40", command], check=True, timeout=20)
        _wait(socket, "Ready. Press question mark for help")
        _tmux(socket, "send-keys", "-t", "guidedog", "w")
        _wait(socket, "Wall, ")
        _tmux(socket, "send-keys", "-t", "guidedog", "Enter")
        _wait(socket, " long")
        _tmux(socket, "send-keys", "-t", "guidedog", "e")
        _wait(socket, "Elements list")
        _tmux(socket, "send-keys", "-t", "guidedog", "w", "a")
        _wait(socket, "Filter wa:")
        _tmux(socket, "send-keys", "-t", "guidedog", "Escape")
        _wait(socket, "Left the elements list")
        _tmux(socket, "send-keys", "-t", "guidedog", "?")
        _wait(socket, "q: quit")
        _tmux(socket, "send-keys", "-t", "guidedog", "q")
        screen = _wait(socket, "Goodbye")
        lines = [line.rstrip() for line in screen.splitlines() if line.strip()]
        expected = ["Simulated scene: seminar room", "Scanning", "Scan done:",
                    "Ready. Press question mark for help", "Help, ", "h: next hazard",
                    "Goodbye"]
        position = 0
        for text in expected:  # in this order, each on a line of its own
            found = next(i for i in range(position, len(lines)) if text in lines[i])
            position = found + 1
        assert lines.count("Ready. Press question mark for help") == 1  # printed once
        assert not BOX.search(screen), "box-drawing characters on the screen"
        assert not DEBRIS.search(screen), f"escape-sequence debris: {DEBRIS.search(screen)}"
        # The log has the session, flushed line by line.
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and "session_end" not in log.read_text():
            time.sleep(0.2)
        events = [json.loads(line) for line in log.read_text().splitlines()]
        types = [e["type"] for e in events]
        assert types[0] == "session_start" and types[-1] == "session_end"
        assert {"scan_start", "scan_done", "key", "focus", "speech", "speech_end"} <= set(types)
        assert [e["key"] for e in events if e["type"] == "key"] == [
            "w", "enter", "e", "w", "a", "escape", "?", "q"]
    finally:
        subprocess.run(["tmux", "-L", socket, "kill-server"], capture_output=True, timeout=20,
                       check=False)


def raw_session(mode: str, keys: list[str], tmp_path: Path,
                done: str = "Goodbye") -> tuple[bytes, str]:
    """Run the console in tmux in ``mode``, send ``keys``, return the raw bytes the program
    wrote to the terminal (``pipe-pane``) and the screen."""
    socket = f"guidedog-raw-{os.getpid()}-{mode}"
    raw = tmp_path / f"{mode}.raw"
    command = (f"sleep 1; cd {ROOT} && NO_COLOR=1 .venv/bin/python -m app browse "
               f"scenes/seminar_room.yaml --speech none --mode {mode}; sleep 120")
    try:
        subprocess.run(["tmux", "-L", socket, "-f", "/dev/null", "new-session", "-d", "-s",
                        "guidedog", "-x", "120", "-y", "40", command], check=True, timeout=20)
        _tmux(socket, "pipe-pane", "-t", "guidedog", "-o", f"cat >> {raw}")
        _wait(socket, "Ready. Press question mark for help")
        for key in keys:
            _tmux(socket, "send-keys", "-t", "guidedog", key)
            time.sleep(0.3)
        screen = _wait(socket, done)
        time.sleep(0.5)
        return raw.read_bytes(), screen
    finally:
        subprocess.run(["tmux", "-L", socket, "kill-server"], capture_output=True, timeout=20,
                       check=False)


PROMPT = re.compile(rb"guidedog>|list [^>\r\n]*>")
"""The console's prompts: the main one and the elements list's."""


def screen_figures(data: bytes) -> dict[str, int]:
    """What a screen reader would hear besides the messages: cursor-position queries, escape
    sequences, blank lines left between messages, and prompts drawn.

    A carriage return goes back to the start of the row, so a prompt wiped by ``\\r``, spaces
    and ``\\r`` leaves the row to the message written over it: no blank line.
    """
    rows = []
    for raw in data.replace(b"\r\n", b"\n").split(b"\n"):
        row = b""
        for part in raw.split(b"\r"):
            row = part + row[len(part):]
        rows.append(row)
    while rows and not rows[-1].strip():
        rows.pop()
    return {"cursor_queries": data.count(b"\x1b[6n"), "escapes": data.count(b"\x1b"),
            "blank_lines": sum(1 for row in rows if not row.strip()),
            "prompts": len(PROMPT.findall(data)),
            "lines": sum(1 for row in rows if row.strip())}


KEYS_PRESSED = ["w", "Enter", "e", "w", "a", "Escape", "h", "h", "h", "?", "q"]


@pytest.mark.parametrize("mode", ["screen-reader", "self-voicing"])
def test_plain_lines_without_queries_escapes_or_blank_padding(tmp_path: Path, mode: str):
    data, screen = raw_session(mode, KEYS_PRESSED, tmp_path)
    figures = screen_figures(data)
    assert (figures["cursor_queries"], figures["escapes"], figures["blank_lines"]) == (
        0, 0, 0), figures
    if mode == "screen-reader":
        assert figures["prompts"] == 0, figures
    else:
        # a prompt after the start and after each key but q, never one a line (the help
        # alone is more than 40 lines)
        assert 1 <= figures["prompts"] <= len(KEYS_PRESSED), figures
    assert figures["lines"] > 60, figures
    lines = [line.rstrip() for line in screen.splitlines() if line.strip()]
    assert lines[0] == "Simulated scene: seminar room" and lines[-1] == "Goodbye"
    assert any(line.startswith("Filter wa: ") for line in lines)
    assert "Left the elements list" in lines and "q: quit" in lines
    assert "w" not in lines  # no key echoed raw
    assert not any(line.startswith("guidedog>") and line != "guidedog>"
                   for line in lines), "a message written after a prompt, not over it"
