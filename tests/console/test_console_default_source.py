"""The bare ``guidedog`` command: the scanner when configured and answering, else the default
scene, saying which."""

from __future__ import annotations

import subprocess
import sys

from tests.conftest import ROOT, write


def _run(tmp_path, text: str) -> subprocess.CompletedProcess:
    cfg = write(tmp_path, "c.yaml", text)
    return subprocess.run([sys.executable, "-m", "app", "--config", str(cfg), "--speech",
                           "text"], capture_output=True, text=True, cwd=ROOT, timeout=120,
                          stdin=subprocess.DEVNULL)


def test_no_scanner_configured_uses_the_default_scene(tmp_path):
    proc = _run(tmp_path, "speech:\n  voice: default\n")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "Simulated scene: seminar room"
    assert any(line.startswith("Scan done") for line in lines)


def test_a_silent_scanner_falls_back_to_the_scene_and_says_so(tmp_path):
    proc = _run(tmp_path, f"sources:\n  laser_port: {tmp_path}/no-laser\n"
                          f"  servo_port: {tmp_path}/no-servo\n")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("The scanner on") and "does not answer" in lines[0]
    assert lines[1] == "Simulated scene: seminar room"
