"""The terminal front end's prompt: drawn once a key, messages written over it, no escapes."""

from __future__ import annotations

import io
import os
import queue
import sys
import threading

from app.console.core import run_keys
from app.console.lines import LineConsole, PromptLine, cells, prompted_stdout
from app.console.session import build_session
from app.console.surveyors import ModelSurveyor
from app.speech import RecordBackend


def test_a_message_is_written_over_the_prompt_and_the_prompt_comes_back_once_idle():
    out = io.StringIO()
    line = PromptLine(out)
    line.show("guidedog> ")
    line.show("guidedog> ")                 # the same prompt stands: not drawn again
    assert out.getvalue() == "guidedog> " and line.drawn == 1
    line.busy()                             # a key: its lines do not bring the prompt back
    line.write("Wall, 2 metres")
    line.write("\n")
    line.write("1 of 4\n")
    assert out.getvalue() == "guidedog> \r          \rWall, 2 metres\n1 of 4\n"
    line.show("list wa> ")                  # the key is done: one prompt
    line.write("Said between keys\n")       # idle: the prompt is put back after the line
    assert out.getvalue().endswith("list wa> \r         \rSaid between keys\nlist wa> ")
    assert line.drawn == 3
    line.clear()
    assert out.getvalue().endswith("list wa> \r         \r") and "\x1b" not in out.getvalue()


def test_prompt_widths_count_terminal_cells():
    assert cells("guidedog> ") == 10
    assert cells("list 椅子> ") == 11          # wide characters take two cells
    assert cells("list e\u0301> ") == 8         # a combining accent takes none


def test_prompted_stdout_puts_print_through_the_prompt_and_restores_it():
    out = io.StringIO()
    line = PromptLine(out)
    before = sys.stdout
    with prompted_stdout(line):
        line.show("guidedog> ")
        print("Goodbye", flush=True)
        assert sys.stdout is line
    assert sys.stdout is before
    assert out.getvalue() == "guidedog> \r          \rGoodbye\nguidedog> \r          \r"


def test_the_console_draws_its_prompt_once_a_key_never_once_a_line(console_config,
                                                                    make_model, wait_for):
    out = io.StringIO()
    holder: list[LineConsole] = []

    def printer(text: str) -> None:
        holder[0].prompt_line.write(text + "\n")  # as print() does through the prompt

    session = build_session(console_config, surveyor=ModelSurveyor([make_model()], "room"),
                            backend=RecordBackend(), printer=printer)
    read, write = os.pipe()
    with os.fdopen(read, "rb", buffering=0) as keys_in:
        console = LineConsole(session, stdin=keys_in, prompt=True, out=out)
        holder.append(console)
        runner = threading.Thread(target=console.run, daemon=True)
        runner.start()
        for drawn, key in enumerate((b"h", b"?", b"q"), 1):  # each once the console waits
            wait_for(lambda n=drawn: out.getvalue().count("guidedog> ") == n
                     and out.getvalue().endswith("guidedog> "), what=f"prompt {drawn}")
            os.write(write, key)
        runner.join(30)
        os.close(write)
    assert not runner.is_alive()
    screen = out.getvalue()
    rows = [row.split("\r")[-1] for row in screen.split("\n")]
    assert any(r.startswith("Help, ") for r in rows) and "q: quit" in rows
    assert rows[-1] == ""  # the prompt is wiped at the end
    assert len(rows) > 45 and screen.count("guidedog> ") == 3  # after the start, h and ?
    assert "\x1b" not in screen
    session.close("test", wait_s=1.0)


class HeldSurveyor(ModelSurveyor):
    """A surveyor whose first scan lasts until the test lets it go."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.entered = threading.Event()
        self.release = threading.Event()

    def survey(self, seed, progress=None):
        self.entered.set()
        assert self.release.wait(30)
        return super().survey(seed, progress)


def test_a_key_during_the_first_scan_is_answered_at_once_and_done_after_it(console_config,
                                                                           make_model,
                                                                           wait_for):
    printed: list[str] = []
    surveyor = HeldSurveyor([make_model()], "room")
    record = RecordBackend()
    session = build_session(console_config, surveyor=surveyor, backend=record,
                            printer=printed.append)
    keys: queue.Queue[str | None] = queue.Queue()
    worker = threading.Thread(target=run_keys, args=(session, keys, True), daemon=True)
    worker.start()
    assert surveyor.entered.wait(30)
    keys.put("h")
    keys.put("h")
    # answered while the scan still runs: information speech cut, "Scanning" said, once
    wait_for(lambda: printed.count("Scanning") == 2, what="the acknowledgement")
    assert not any(line.endswith("of 2") for line in printed)
    surveyor.release.set()
    wait_for(lambda: printed and printed[-1].endswith("2 of 2"), what="both keys done")
    ready = next(i for i, line in enumerate(printed) if line.startswith("Ready"))
    assert [line for line in printed[ready + 1:] if line.endswith("of 2")] == [
        printed[-2], printed[-1]]                     # done in order, after the start
    assert printed[-2].endswith("1 of 2")
    keys.put(None)
    worker.join(30)
    said = [r.text for r in record.records]
    assert said.count("Scanning") >= 1
    session.close("test", wait_s=0)


def test_no_prompt_is_drawn_into_a_file_or_a_pipe(console_config, make_model, monkeypatch):
    session = build_session(console_config, surveyor=ModelSurveyor([make_model()], "room"),
                            backend=RecordBackend(), printer=lambda text: None)
    monkeypatch.setattr(sys, "stdout", io.StringIO())   # not a terminal
    assert LineConsole(session, prompt=True).prompt_line is None
    assert LineConsole(session, prompt=True, out=io.StringIO()).prompt_line is not None
    session.close("test", wait_s=0)
