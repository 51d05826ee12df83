"""Run a trial script against the real console, headless: keys in, speech out, all logged.

The runner builds the same :class:`~app.console.session.ConsoleSession` a live
``guidedog browse`` drives (``build_session``), starts it (it says the source and scans), and
feeds it the script's steps. Every line the console announces is captured, in order, as it is
printed (a ``said`` event, added to ``trial-log.md``'s types): that is what ``expect`` matches
and what a replay compares, because it does not depend on timing the way the speech queue
does (a browse message replaced by the next key is never spoken, but it was said).

Every event goes to a :class:`~app.console.events.JsonlEventLog` (one fsync'd JSON line
each) and to an in-memory :class:`Recorder` that ``wait`` steps watch.

Added event types (``trial-log.md`` allows more): ``said`` (``text``: one announced line),
``step`` (``step``, ``of``, ``kind``, ``args``) before each step and ``step_done``
(``step``, ``of``, ``outcome``: done / failed / timed out, ``detail``) after it, and
``answer`` (``question``, ``answer``, ``correct``: the expected answer or null, ``right``:
true / false / null) for an answer step.

``said`` is what was printed; ``heard`` is stricter: a ``speech_end`` with ``completed`` true,
the message spoken to its end by the backend, not cut off by a later key and not dropped.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app import __version__
from app.config import Config, plain
from app.console import JsonlEventLog, build_session
from app.console.browse import all_items
from app.console.session import ConsoleSession
from app.trial.script import DEFAULT_WAIT_S, ScriptError, Step, TrialScript, metres

Out = Callable[[str], None]


@dataclass
class Event:
    """One event as the recorder saw it: index, type, fields, seconds since the start."""

    index: int
    type: str
    fields: dict[str, Any]
    t: float


class Recorder:
    """Keeps every event of a session in memory (thread-safe) and forwards it to a log.

    The console emits from its own thread and the speaker from another; ``wait_for`` lets a
    script step block until an event arrives.

    Args:
        forward: the log sink, or None.
        clock: monotonic seconds.
    """

    def __init__(self, forward: Callable[..., None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._forward = forward
        self._clock = clock
        self._t0 = clock()
        self._cond = threading.Condition()
        self.events: list[Event] = []

    def __call__(self, type: str, /, **fields: Any) -> None:
        """Record one event and forward it."""
        with self._cond:
            self.events.append(Event(len(self.events), type, fields, self._clock() - self._t0))
            self._cond.notify_all()
        if self._forward is not None:
            self._forward(type, **fields)

    def now(self) -> float:
        """Seconds since the recorder started."""
        return self._clock() - self._t0

    def count(self, type: str, since: int = 0) -> int:
        """How many events of ``type`` there have been from index ``since`` on."""
        with self._cond:
            return sum(1 for e in self.events[since:] if e.type == type)

    def size(self) -> int:
        """The number of events so far."""
        with self._cond:
            return len(self.events)

    def find(self, type: str, since: int, text: str | None = None) -> Event | None:
        """The first event of ``type`` from index ``since`` on (its text containing ``text``,
        case-insensitive, when given)."""
        with self._cond:
            return self._find(type, since, text)

    def _find(self, type: str, since: int, text: str | None) -> Event | None:
        for e in self.events[since:]:
            if e.type == type and (text is None or
                                   _norm(text) in _norm(str(e.fields.get("text", "")))):
                return e
        return None

    def wait_for(self, type: str, since: int, timeout: float,
                 text: str | None = None) -> Event | None:
        """Block until :meth:`find` finds one, or ``timeout`` seconds pass (None)."""
        deadline = self._clock() + timeout
        with self._cond:
            while True:
                found = self._find(type, since, text)
                if found is not None:
                    return found
                left = deadline - self._clock()
                if left <= 0:
                    return None
                self._cond.wait(min(left, 0.1))


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _norm(text: str) -> str:
    """Lower case, single spaces: what ``expect`` compares."""
    return re.sub(r"\s+", " ", text).strip().casefold()


@dataclass
class _Task:
    name: str
    near: str | None
    within: float | None
    target: tuple[float, float] | None
    started: float
    first_event: int
    step: int
    said: list[str] = field(default_factory=list)
    said_from: int = 0


@dataclass
class TrialResult:
    """How a trial went.

    Attributes:
        passed: every step passed and every task was done.
        steps_run: how many steps ran.
        failure: the one-line reason when it did not pass ("" when it did).
        log_path: where the log is.
        duration_s: seconds from the start to the end.
        session: the session id in the log.
    """

    passed: bool
    steps_run: int
    failure: str
    log_path: Path
    duration_s: float
    session: str
    tasks: list[dict[str, Any]] = field(default_factory=list)


def default_log_path(script: TrialScript, config: Config, participant: str | None) -> Path:
    """``trial.log_dir``/SCRIPT-PARTICIPANT-YYYYMMDDTHHMMSS.jsonl; when ``trial.log_dir`` is
    empty, in ``$XDG_STATE_HOME/guidedog/logs`` (:func:`app.resources.logs_dir`)."""
    from app.resources import stamped_log

    who = re.sub(r"[^A-Za-z0-9_.-]+", "_", participant or "anonymous")
    return stamped_log(config.trial.log_dir, script.path.stem, who)


def trial_config(config: Config, script: TrialScript, *, speech: str | None = None,
                 voice: str | None = None, seed: int | None = None) -> Config:
    """The configuration a trial runs with: the script's speech, voice and seed, unless the
    command line gave them (``speech``, ``voice``, ``seed``); text speech by default."""
    backend: Any = speech or script.speech or "text"     # a name both loaders have checked
    sp = dataclasses.replace(config.speech, backend=backend,
                             voice=voice or script.voice or config.speech.voice)
    out = dataclasses.replace(config, speech=sp)
    chosen = seed if seed is not None else script.seed
    if chosen is not None:
        out = dataclasses.replace(out, analysis=dataclasses.replace(out.analysis, seed=chosen))
    return out


def headless_mode(config: Config) -> Any:
    """The console mode for a headless run: as configured, but speech-only still captures
    the lines (the trial's printer decides what is shown), so it runs as self-voicing."""
    mode = config.console.mode
    return "self-voicing" if mode == "speech-only" else mode


def item_point(session: ConsoleSession, item_id: str) -> tuple[float, float] | None:
    """Scene coordinates of the item ``item_id`` of the current model, or None if absent."""
    for item in all_items(session.model):
        if item.get("id") != item_id:
            continue
        p = item.get("position") or item.get("center")
        if p is None:
            return None
        walker = session.surveyor.walker
        if walker is None:
            return float(p[0]), float(p[1])
        return walker.to_world(p)
    return None


class TrialRunner:
    """Runs one checked script, printing one line per step.

    Args:
        script: the checked script.
        config: the configuration to run with (see :func:`trial_config`).
        log_path: the JSON Lines log (appended to).
        participant: overrides the script's participant.
        out: prints one line of output (default ``print``).
        show_said: print every line the console says, as ``said: ...``.
        sleep: waits for pause steps (injected in tests).
        ask: asks the participant a question at the terminal and returns the answer, for
            answer steps without a scripted ``given`` answer; None when there is no one to ask.
        maps_dir: draw the floor map of every scan into this folder (``scan-01.png``, ...,
            see :mod:`app.maps`), with the route to the open task's item; None draws none.
    """

    def __init__(self, script: TrialScript, config: Config, log_path: Path, *,
                 participant: str | None = None, out: Out | None = None,
                 show_said: bool = True, sleep: Callable[[float], None] = time.sleep,
                 ask: Callable[[str], str] | None = None,
                 maps_dir: Path | None = None) -> None:
        self.script = script
        self.config = config
        self.log_path = Path(log_path)
        #: why the log stopped early (a full disk) once run, or None
        self.log_error: str | None = None
        self.participant = participant if participant is not None else script.participant
        self._out = out or (lambda line: print(line, flush=True))
        self._show_said = show_said
        self._sleep = sleep
        self._ask = ask
        self.maps_dir = maps_dir
        self._session: ConsoleSession | None = None
        self._scans: list[tuple[dict[str, Any], str | None, str]] = []
        self._heard_from = 0
        self.said: list[tuple[str, int]] = []
        self._expect_from = 0
        self._last_expect = 0
        self._wait_from = 0
        self._task: _Task | None = None
        self._tasks: list[dict[str, Any]] = []
        self._step_no = 0

    # -- output ------------------------------------------------------------------------

    def _printer(self, recorder: Recorder) -> Callable[[str], None]:
        def printer(line: str) -> None:
            self.said.append((line, self._step_no))
            recorder("said", text=line, step=self._step_no)
            if self._show_said:
                self._out(f"said: {line}")
        return printer

    # -- running -----------------------------------------------------------------------

    def run(self) -> TrialResult:
        """Run the script to its end, or to the first step that fails.

        Returns:
            The result; a failed expectation, a timed-out wait or an unfinished task is a
            result, not an exception.

        Raises:
            ScriptError: the task names an item the scan does not have.
        """
        log = JsonlEventLog(self.log_path, fsync=self.config.trial.fsync)
        recorder = Recorder(self._watch_scans(log))
        session: ConsoleSession | None = None
        total = len(self.script.steps)
        reason = "error"
        failure = ""
        steps_run = 0
        try:
            session = build_session(self.config, self.script.source, on_event=recorder,
                                    printer=self._printer(recorder),
                                    mode=headless_mode(self.config))
            self._session = session
            recorder("session_start", participant=self.participant, source=self.script.source,
                     voice=self.config.speech.voice, config=plain(self.config),
                     version=__version__, seed=self.config.analysis.seed,
                     trial=self.script.name, script=str(self.script.path), steps=total,
                     speech=self.config.speech.backend)
            session.start()
            for step in self.script.steps:
                self._step_no = step.number
                steps_run = step.number
                recorder("step", step=step.number, of=total, kind=step.kind, args=step.args)
                ok, detail = self._do(step, session, recorder)
                outcome = ("started" if step.kind == "task" else "done") if ok else (
                    "timed out" if step.kind == "wait" else "failed")
                recorder("step_done", step=step.number, of=total, outcome=outcome,
                         detail=detail)
                self._out(f"Step {step.number} of {total}: {step.describe()}: {outcome}"
                          + (f", {detail}" if detail else ""))
                if ok:
                    self._check_task(session, recorder)
                if not ok:
                    failure = (f"{self.script.path}: step {step.number} of {total}: "
                               f"{step.describe()}: {outcome}: {detail}")
                    reason = f"step {step.number} {outcome}"
                    break
            else:
                failure = self._end_task(session, recorder, done=False)
                reason = "script done" if not failure else "task not done"
                if not failure and not self.script.scans_may_fail:
                    failure = self._scans_failed(recorder)
                    reason = "scans failed" if failure else reason
            return self._result(not failure, steps_run, failure, recorder, log)
        except KeyboardInterrupt:
            reason = "interrupted"
            raise
        except ScriptError as exc:
            recorder("error", message=str(exc))
            reason = "bad script"
            raise
        except Exception as exc:
            recorder("error", message=f"{type(exc).__name__}: {exc}")
            raise
        finally:
            if session is not None:
                session.close(reason)
            else:
                recorder("session_end", reason=reason)
            log.close()
            self.log_error = log.error
            self._draw_maps()

    # -- maps --------------------------------------------------------------------------

    def _watch_scans(self, log: JsonlEventLog) -> Callable[..., None]:
        """The log sink, keeping each scan's model (and the open task's item) for a map."""
        def forward(type: str, /, **fields: Any) -> None:
            log(type, **fields)
            session = self._session
            if type == "scan_done" and self.maps_dir is not None and session is not None \
                    and session.model is not None:
                where = ""
                walker = session.surveyor.walker
                if walker is not None:
                    x, y = walker.position
                    where = (f", from x {x:.1f}, y {y:.1f} metres, heading "
                             f"{walker.heading:.0f} degrees")
                near = self._task.near if self._task is not None else None
                self._scans.append((copy.deepcopy(session.model), near, where))
        return forward

    def _draw_maps(self) -> None:
        """One picture a scan into :attr:`maps_dir`, and one line saying so."""
        if self.maps_dir is None:
            return
        from app.errors import InputError
        from app.maps import write_map
        from app.routes.plan import plan_route

        drawn = 0
        for k, (model, near, where) in enumerate(self._scans, 1):
            route, label = None, "route"
            item = next((it for it in all_items(model) if it.get("id") == near), None)
            if item is not None:
                planned = plan_route(model, item, self.config.routes)
                if planned is not None:
                    route, label = planned.waypoints, f"route to {near}"
            path = self.maps_dir / f"scan-{k:02d}.png"
            try:
                write_map(path, model, route=route, route_label=label,
                          title=f"{self.script.name}: scan {k}{where}")
                drawn += 1
            except InputError as exc:
                self._out(f"Map of scan {k}: not drawn: {exc}")
        self._out(f"Maps: {drawn} of {_plural(len(self._scans), 'scan')} drawn in "
                  f"{self.maps_dir}")

    def _scans_failed(self, recorder: Recorder) -> str:
        """The failure line when a scan of the session failed (a trial whose scans all failed
        tested nothing), or ""."""
        events = list(recorder.events)
        started = sum(1 for e in events if e.type == "scan_start")
        failed = started - sum(1 for e in events if e.type == "scan_done")
        if failed <= 0:
            return ""
        errors = [str(e.fields.get("message", "")) for e in events if e.type == "error"]
        why = f" (last error: {errors[-1][:120]})" if errors else ""
        return (f"{self.script.path}: {failed} of {started} scans failed{why}; expected "
                "every scan to succeed (scans_may_fail: true in the script if that is the "
                "test)")

    def _result(self, passed: bool, steps_run: int, failure: str, recorder: Recorder,
                log: JsonlEventLog) -> TrialResult:
        total = len(self.script.steps)
        took = recorder.now()
        if passed:
            self._out(f"Trial {self.script.name}: passed, {total} of {total} steps in "
                      f"{took:.1f} seconds; log {self.log_path}")
        else:
            self._out(f"Trial {self.script.name}: failed at step {steps_run} of {total} after "
                      f"{took:.1f} seconds; log {self.log_path}")
        return TrialResult(passed, steps_run, failure, self.log_path, took, log.session,
                           self._tasks)

    def _do(self, step: Step, session: ConsoleSession, recorder: Recorder) -> tuple[bool, str]:
        a = step.args
        if step.kind in ("key", "keys"):
            for key in a["keys"]:
                if session.done:
                    return False, f"the console had already quit before key {key}"
                session.handle_key(key)
            return True, ""
        if step.kind == "wait":
            start = time.monotonic()
            if a["event"] == "quiet":
                speaker = session.announcer.speaker
                if speaker is not None and not speaker.wait_idle(a["timeout"]):
                    return False, f"still speaking after {a['timeout']:g} seconds"
                return True, f"after {time.monotonic() - start:.1f} seconds"
            found = recorder.wait_for(a["event"], self._wait_from, a["timeout"], a["text"])
            if found is None:
                what = a["event"] + (f" saying \"{a['text']}\"" if a["text"] else "")
                return False, f"no {what} within {a['timeout']:g} seconds"
            self._wait_from = found.index + 1
            return True, f"after {time.monotonic() - start:.1f} seconds"
        if step.kind == "expect":
            return self._expect(step, recorder, session)
        if step.kind == "answer":
            return self._answer(step, recorder)
        if step.kind == "walk":
            return self._walk(step, session)
        if step.kind == "task":
            failure = self._end_task(session, recorder, done=False, replaced=True)
            if failure:
                return False, failure.split(": not done: ", 1)[-1]
            self._start_task(step, session, recorder)
            return True, ""
        self._sleep(a["seconds"])
        return True, ""

    def _expect(self, step: Step, recorder: Recorder,
                session: ConsoleSession | None = None) -> tuple[bool, str]:
        a = step.args
        lines = [text for text, _ in self.said[self._expect_from:]]
        since = "the start" if not self._last_expect else f"step {self._last_expect}"
        self._expect_from = len(self.said)
        self._last_expect = step.number
        heard_to_end = ""
        if a.get("heard"):
            ok, heard_to_end = self._heard(a["heard"], since, recorder, session)
            if not ok:
                return False, heard_to_end
        heard = ""
        if a["said"]:
            match = next((line for line in lines
                          if any(_norm(s) in _norm(line) for s in a["said"])), None)
            if match is None:
                last = f'; the last thing said was "{lines[-1]}"' if lines else \
                    "; nothing was said"
                want = " or ".join(f'"{s}"' for s in a["said"])
                return False, f"expected {want} to be said since {since}{last}"
            heard = f'said "{match}"'
        for line in lines:
            bad = next((s for s in a["not_said"] if _norm(s) in _norm(line)), None)
            if bad is not None:
                return False, f'expected "{bad}" not to be said since {since}, but heard ' \
                              f'"{line}"'
        if a["collisions"] is not None:
            n = recorder.count("collision")
            if n > a["collisions"]:
                return False, f"expected at most {a['collisions']} collisions, there were {n}"
        return True, "; ".join(d for d in (heard_to_end, heard) if d)

    def _heard(self, phrases: list[str], since: str, recorder: Recorder,
               session: ConsoleSession | None) -> tuple[bool, str]:
        """Whether one of ``phrases`` was spoken to its end since the last expect: the
        speech still queued is let finish first (up to the default wait)."""
        speaker = session.announcer.speaker if session is not None else None
        if speaker is not None:
            speaker.wait_idle(DEFAULT_WAIT_S)
        events = list(recorder.events[self._heard_from:])
        self._heard_from += len(events)

        def has(e: Event) -> bool:
            return any(_norm(s) in _norm(str(e.fields.get("text", ""))) for s in phrases)

        done = next((e for e in events if e.type == "speech_end" and has(e)
                     and e.fields.get("completed") is True), None)
        if done is not None:
            return True, f'heard to the end "{done.fields.get("text")}"'
        want = " or ".join(f'"{s}"' for s in phrases)
        cut = next((e for e in events if e.type == "speech_end" and has(e)), None)
        dropped = next((e for e in events if e.type == "speech_dropped" and has(e)), None)
        said = next((line for line, _ in self.said if any(_norm(s) in _norm(line)
                                                            for s in phrases)), None)
        if cut is not None:
            what = f'"{cut.fields.get("text")}" was cut off before its end'
        elif dropped is not None:
            what = (f'"{dropped.fields.get("text")}" was never spoken (dropped: '
                    f'{dropped.fields.get("reason")})')
        elif said is not None:
            what = f'"{said}" was printed but never spoken'
        else:
            what = "nothing like it was said"
        return False, f"expected {want} to be heard to the end since {since}; {what}"

    def _answer(self, step: Step, recorder: Recorder) -> tuple[bool, str]:
        """Record the participant's answer: the script's ``given`` one, or asked."""
        a = step.args
        answer = a["given"]
        if answer is None:
            if self._ask is None:
                return False, ("no answer: the script gives none (given: ANSWER) and there is "
                               "no terminal to ask the participant on")
            answer = self._ask(a["question"]).strip()
        right = None if a["correct"] is None else _norm(answer) == _norm(a["correct"])
        recorder("answer", question=a["question"], answer=answer, correct=a["correct"],
                 right=right)
        verdict = "" if right is None else (", right" if right else
                                            f", wrong: expected \"{a['correct']}\"")
        return True, f'answer "{answer}"{verdict}'

    def _walk(self, step: Step, session: ConsoleSession) -> tuple[bool, str]:
        a = step.args
        results = session.walk(forward=a["forward"], turn=a["turn"])
        walker = session.surveyor.walker
        stop = next((r for r in results if r.kind in ("bump", "fall")), None)
        where = ""
        if walker is not None:
            x, y = walker.position
            where = (f"now at x {x:.2f}, y {y:.2f} metres, heading "
                     f"{walker.heading:.0f} degrees")
        if stop is not None:
            what = "bumped into " + stop.what if stop.kind == "bump" else "fell: " + stop.what
            return True, f"{what}; {where}"
        return True, where

    # -- tasks -------------------------------------------------------------------------

    def _start_task(self, step: Step, session: ConsoleSession, recorder: Recorder) -> None:
        a = step.args
        target = None
        if a["near"] is not None:
            target = item_point(session, a["near"])
            if target is None:
                have = ", ".join(str(i.get("id")) for i in all_items(session.model)) or \
                    "nothing"
                raise ScriptError(f"trial script {self.script.path}: step {step.number} of "
                                  f"{len(self.script.steps)}: task {a['name']}: {a['near']} "
                                  f"is not in the scan (or has no position); expected one of: "
                                  f"{have}")
        self._task = _Task(a["name"], a["near"], a["within"], target, recorder.now(),
                           recorder.size(), step.number, list(a["said"]), len(self.said))
        recorder("task_start", name=a["name"], duration_s=0.0, keys=0, near=a["near"],
                 within=a["within"], said=a["said"] or None,
                 target=None if target is None else [round(v, 3) for v in target],
                 step=step.number)

    def _distance(self, session: ConsoleSession) -> float | None:
        task = self._task
        walker = session.surveyor.walker
        if task is None or task.target is None or walker is None:
            return None
        return math.dist(walker.position, task.target)

    def _check_task(self, session: ConsoleSession, recorder: Recorder) -> None:
        task = self._task
        if task is None:
            return
        if task.said:
            match = next((line for line, _ in self.said[task.said_from:]
                          if any(_norm(s) in _norm(line) for s in task.said)), None)
            if match is not None:
                self._finish_task(recorder, True, f'heard "{match}"')
            return
        if task.target is None:
            return
        d = self._distance(session)
        if d is not None and task.within is not None and d <= task.within:
            self._finish_task(recorder, True, f"within {d:.2f} metres of {task.near}")

    def _finish_task(self, recorder: Recorder, success: bool, why: str) -> None:
        task = self._task
        assert task is not None
        self._task = None
        took = recorder.now() - task.started
        keys = recorder.count("key", task.first_event)
        walks = recorder.count("walk", task.first_event)
        recorder("task_done", name=task.name, duration_s=round(took, 3), keys=keys,
                 success=success, walks=walks, reason=why)
        self._tasks.append({"name": task.name, "success": success, "duration_s": took,
                            "keys": keys})
        verdict = "done" if success else "not done"
        self._out(f"Task {task.name}: {verdict} in {took:.1f} seconds, {_plural(keys, 'key')}, "
                  f"{_plural(walks, 'walk')}; {why}")

    def _end_task(self, session: ConsoleSession | None, recorder: Recorder, *, done: bool,
                  replaced: bool = False) -> str:
        """Close the open task at a new task or at the end; the failure line, or ""."""
        task = self._task
        if task is None:
            return ""
        if task.near is None and not task.said:
            self._finish_task(recorder, True, "the next task began" if replaced else
                              "the script ended")
            return ""
        if task.said:
            why = "never heard " + " or ".join(f'"{s}"' for s in task.said)
        else:
            d = self._distance(session) if session is not None else None
            away = f", {d:.2f} metres away" if d is not None else ""
            why = f"never came within {metres(task.within or 0)} of {task.near}{away}"
        self._finish_task(recorder, done, why)
        return (f"{self.script.path}: step {task.step} of {len(self.script.steps)}: task "
                f"{task.name}: not done: {why}")
