"""Trial scripts (``trials/*.yaml``, ``trial-log.md``): read, check, and turn into steps.

Everything is checked before the trial runs: the top-level keys, the source (it must exist),
every step's kind and arguments, every key name. A problem raises :class:`ScriptError` (exit
status 2) with one line: the script, the step number, what was wrong and what was expected.

Steps (one mapping each, with exactly one of these keys)::

    - key: s                                  # one key, as the console names it
    - keys: [d, d]                            # several keys, in order
    - wait: {event: scan_done, timeout: 10}   # an event since the last wait (text: optional)
    - wait: {event: quiet}                    # until everything queued has been spoken
    - expect: {said: "door"}                  # said since the last expect (a list: any of)
    - expect: {not_said: "bump", collisions: 0}
    - expect: {heard: "stairs"}               # spoken to its end (not cut off, not dropped)
    - answer: {question: How many chairs?, correct: 4}   # the participant's answer, logged
    - walk: {forward: 1.0, turn: 90}          # simulated scenes: turn (degrees left), then walk
    - task: {name: reach door, done_when: {near: door-1, within: 0.8}}
    - pause: 0.5                              # seconds
"""

from __future__ import annotations

import math
import re
import string
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.config import Config
from app.errors import InputError
from app.sources import resolve_path, source_kind
from app.yamlfile import read_yaml, short

STEP_KINDS = ("key", "keys", "wait", "expect", "walk", "task", "pause", "answer")
TOP_KEYS = ("name", "description", "participant", "scene", "cloud", "scanner", "source",
            "voice", "speech", "seed", "steps", "scans_may_fail")
MAX_NUMBER = 1.0e6        # no number in a script means anything beyond this
MAX_WAIT_S = 600.0        # a wait's timeout, like a pause, is at most ten minutes
SPEECH_BACKENDS = ("text", "espeak", "espeak-to-wav", "record", "speechd", "none")
NAMED_KEYS = ("enter", "escape", "tab", "backspace", "space", "up", "down", "left", "right",
              "home", "end", "pageup", "pagedown", "delete", "c-c", "c-d")
"""The console's names for keys that are not characters (``app.console.lines.decode``)."""
WAIT_EVENTS = ("quiet", "key", "speech", "speech_end", "speech_dropped", "said", "scan_start",
               "scan_done", "warning", "focus", "walk", "collision", "error", "guidance",
               "task_start", "task_done")
"""What a ``wait`` step can wait for: ``quiet`` (nothing left to say: the speaker is idle) or an
event type (one logged since the last wait)."""
DEFAULT_WAIT_S = 10.0
DEFAULT_WITHIN_M = 0.8
_CONTROL = re.compile(r"^c-[a-z]$")
_FUNCTION = re.compile(r"^f([1-9]|1[0-9]|2[0-4])$")


class ScriptError(InputError):
    """A trial script is wrong: one line naming the script, the step and what was expected."""


@dataclass(frozen=True)
class Step:
    """One checked step of a script.

    Attributes:
        number: 1-based position in the script.
        kind: one of :data:`STEP_KINDS`.
        args: the checked arguments: ``keys`` (list of key names) for key and keys; ``event``,
            ``timeout``, ``text`` for wait; ``said`` (list, any of), ``not_said`` (list),
            ``heard`` (list, any of: spoken to the end), ``collisions`` (int or None) for
            expect; ``question``, ``given`` (the scripted answer, or None: asked at the
            terminal) and ``correct`` (or None) for answer; ``forward``, ``turn`` for walk;
            ``name``, ``near``, ``within``, ``said`` (list) for task; ``seconds`` for pause.
    """

    number: int
    kind: str
    args: dict[str, Any]

    def describe(self) -> str:
        """The step in words, for its outcome line ("keys d d", "expect "open"")."""
        a = self.args
        if self.kind in ("key", "keys"):
            return f"{self.kind} " + " ".join(a["keys"])
        if self.kind == "wait":
            text = f" saying \"{a['text']}\"" if a.get("text") else ""
            return f"wait for {a['event']}{text} (up to {_num(a['timeout'])} seconds)"
        if self.kind == "expect":
            parts = []
            if a["said"]:
                parts.append(" or ".join(f'"{s}"' for s in a["said"]))
            if a["not_said"]:
                parts.append("not " + " or ".join(f'"{s}"' for s in a["not_said"]))
            if a.get("heard"):
                parts.append(" or ".join(f'"{s}"' for s in a["heard"]) + " heard to the end")
            if a["collisions"] is not None:
                parts.append(f"at most {a['collisions']} collisions")
            return "expect " + ", ".join(parts)
        if self.kind == "walk":
            parts = []
            if a["turn"]:
                side = "left" if a["turn"] > 0 else "right"
                parts.append(f"turn {_num(abs(a['turn']))} degrees {side}")
            if a["forward"]:
                way = "forward" if a["forward"] > 0 else "back"
                parts.append(f"{way} {metres(abs(a['forward']))}")
            return "walk " + ", then ".join(parts)
        if self.kind == "task":
            if a["said"]:
                return f"task {a['name']} (until " + " or ".join(
                    f'"{s}"' for s in a["said"]) + " is said)"
            if a["near"] is None:
                return f"task {a['name']}"
            return f"task {a['name']} (within {metres(a['within'])} of {a['near']})"
        if self.kind == "answer":
            return f"answer \"{a['question']}\""
        return f"pause {_num(a['seconds'])} seconds"


@dataclass(frozen=True)
class TrialScript:
    """A checked trial script.

    Attributes:
        path: the script file.
        name: the trial's name.
        participant: free text, or None.
        source: the source as the console takes it (a resolved scene or cloud path, or
            ``scanner``).
        source_kind: ``scene``, ``file`` or ``scanner``.
        voice: a voice profile name, or None (the configured one).
        speech: a speech backend, or None (``text``).
        seed: the analysis seed, or None (the configured one).
        steps: the steps in order.
        description: free text.
        scans_may_fail: a failed scan is what the trial tests (otherwise it fails the trial).
    """

    path: Path
    name: str
    participant: str | None
    source: str
    source_kind: str
    voice: str | None
    speech: str | None
    seed: int | None
    steps: tuple[Step, ...] = field(default_factory=tuple)
    description: str = ""
    scans_may_fail: bool = False


def _num(value: float) -> str:
    """A number as said: 1, 0.5, 1.25."""
    return f"{value:g}"


def metres(value: float) -> str:
    """A length with its unit spelled out: "1 metre", "0.8 metres"."""
    return f"{value:g} metre" + ("" if value == 1 else "s")


def valid_keys(config: Config) -> set[str]:
    """Every key name the console understands with this configuration's key map."""
    return set(config.console.keys) | set(NAMED_KEYS)


def is_key_name(name: str, config: Config) -> bool:
    """A key the console can be given: bound, named, a character, ``c-x`` or ``f1``."""
    if name in valid_keys(config):
        return True
    if len(name) == 1 and name in string.printable and name not in string.whitespace:
        return True  # typed into the elements list's filter
    return bool(_CONTROL.match(name) or _FUNCTION.match(name))


class _Checker:
    """Builds the error lines for one script."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, what: str) -> ScriptError:
        return ScriptError(f"trial script {self.path}: {where}: {what}")

    def number(self, where: str, name: str, value: Any, *, low: float | None = None,
               positive: bool = False, high: float = MAX_NUMBER) -> float:
        """A finite number within ``low`` (or above 0) and ``high`` (in absolute value)."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"{name} is {short(value)}; expected a number")
        if isinstance(value, int) and abs(value) > MAX_NUMBER:
            raise self.fail(where, f"{name} is {short(value)}; expected at most {high:g}")
        if not math.isfinite(value):
            raise self.fail(where, f"{name} is {value}; expected a finite number")
        if positive and value <= 0:
            raise self.fail(where, f"{name} is {value:g}; expected a number above 0")
        if low is not None and value < low:
            raise self.fail(where, f"{name} is {value:g}; expected at least {low:g}")
        if abs(value) > high:
            raise self.fail(where, f"{name} is {value:g}; expected at most {high:g}")
        return float(value)

    def mapping(self, where: str, kind: str, value: Any, allowed: Sequence[str],
                required: Sequence[str] = ()) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(where, f"{kind} needs a mapping of {', '.join(allowed)}; found "
                                   f"{short(value)}")
        unknown = [k for k in value if k not in allowed]
        if unknown:
            raise self.fail(where, f"{kind} has an unknown setting {unknown[0]!r}; expected "
                                   + ", ".join(allowed))
        missing = [k for k in required if k not in value]
        if missing:
            raise self.fail(where, f"{kind} is missing {missing[0]!r}")
        return value

    def texts(self, where: str, name: str, value: Any) -> list[str]:
        items = value if isinstance(value, list) else [value]
        out = []
        for item in items:
            if isinstance(item, bool) or not isinstance(item, str | int | float) or \
                    not str(item).strip():
                raise self.fail(where, f"{name} is {short(item)}; expected a phrase (text) or a "
                                       "list of phrases")
            out.append(str(item))
        return out


def _key_names(check: _Checker, where: str, value: Any, config: Config, many: bool) -> list[str]:
    items = value if many else [value]
    if many and (not isinstance(value, list) or not value):
        raise check.fail(where, f"keys is {short(value)}; expected a list of key names, e.g. "
                                "[d, d]")
    names = []
    for item in items:
        if isinstance(item, bool) or item is None or isinstance(item, list | dict):
            raise check.fail(where, f"{short(item)} is not a key name (quote it in the YAML); "
                                    "expected a key such as s, h, H, enter, escape, up, c-c")
        name = str(item)
        if not is_key_name(name, config):
            if name.lower() in valid_keys(config) and len(name) > 1:
                raise check.fail(where, f"{name!r} is not a key name; expected "
                                        f"{name.lower()!r} (key names are lower case)")
            raise check.fail(where, f"{name!r} is not a key name; expected one of "
                                    + ", ".join(sorted(valid_keys(config)))
                                    + ", or a single character")
        names.append(name)
    return names


def _step(check: _Checker, number: int, total: int, raw: Any, config: Config,
          kind_of_source: str) -> Step:
    where = f"step {number} of {total}"
    if not isinstance(raw, Mapping) or len(raw) != 1:
        raise check.fail(where, f"{short(raw)} is not a step; expected one of "
                                + ", ".join(f"{k}:" for k in STEP_KINDS))
    kind, value = next(iter(raw.items()))
    if kind not in STEP_KINDS:
        raise check.fail(where, f"{kind!r} is not a kind of step; expected one of "
                                + ", ".join(STEP_KINDS))
    args: dict[str, Any]
    if kind in ("key", "keys"):
        args = {"keys": _key_names(check, where, value, config, kind == "keys")}
    elif kind == "wait":
        m = check.mapping(where, "wait", value, ("event", "timeout", "text"), ("event",))
        event = m["event"]
        if event not in WAIT_EVENTS:
            raise check.fail(where, f"wait for {event!r}: not an event; expected one of "
                                    + ", ".join(WAIT_EVENTS))
        timeout = check.number(where, "timeout", m.get("timeout", DEFAULT_WAIT_S),
                               positive=True, high=MAX_WAIT_S)
        text = check.texts(where, "text", m["text"])[0] if "text" in m else None
        args = {"event": event, "timeout": timeout, "text": text}
    elif kind == "expect":
        m = check.mapping(where, "expect", value, ("said", "not_said", "heard", "collisions"))
        if not m:
            raise check.fail(where, "expect is empty; expected said, not_said, heard or "
                                    "collisions")
        collisions = m.get("collisions")
        if collisions is not None:
            collisions = int(check.number(where, "collisions", collisions, low=0,
                                          high=10_000))
        args = {"said": check.texts(where, "said", m["said"]) if "said" in m else [],
                "not_said": check.texts(where, "not_said", m["not_said"])
                if "not_said" in m else [],
                "heard": check.texts(where, "heard", m["heard"]) if "heard" in m else [],
                "collisions": collisions}
    elif kind == "walk":
        m = check.mapping(where, "walk", value, ("forward", "turn"))
        forward = check.number(where, "forward", m.get("forward", 0.0))
        turn = check.number(where, "turn", m.get("turn", 0.0), high=3600.0)
        if not forward and not turn:
            raise check.fail(where, "walk goes nowhere; expected forward (metres) or turn "
                                    "(degrees)")
        if abs(forward) > 50:
            raise check.fail(where, f"forward is {forward:g}; expected at most 50 metres")
        if kind_of_source != "scene":
            what = "a cloud file" if kind_of_source == "file" else "the scanner"
            raise check.fail(where, "walk needs a simulated scene (scene: FILE); this trial's "
                                    f"source is {what}")
        args = {"forward": forward, "turn": turn}
    elif kind == "task":
        m = check.mapping(where, "task", value, ("name", "done_when"), ("name",))
        name = check.texts(where, "name", m["name"])[0]
        near, within, said = None, None, []
        if "done_when" in m:
            d = check.mapping(where, "done_when", m["done_when"], ("near", "within", "said"))
            if ("near" in d) == ("said" in d):
                raise check.fail(where, "done_when needs exactly one of near: ITEM_ID (with "
                                        "within: METRES) or said: PHRASE")
            if "said" in d:
                said = check.texts(where, "said", d["said"])
                if "within" in d:
                    raise check.fail(where, "within goes with near, not with said")
            else:
                near = check.texts(where, "near", d["near"])[0]
                within = check.number(where, "within", d.get("within", DEFAULT_WITHIN_M),
                                      positive=True, high=100.0)
                if kind_of_source != "scene":
                    raise check.fail(where, "done_when near needs a simulated scene "
                                            "(scene: FILE)")
        args = {"name": name, "near": near, "within": within, "said": said}
    elif kind == "answer":
        m = check.mapping(where, "answer", value, ("question", "given", "correct"),
                          ("question",))
        for name in ("question", "given", "correct"):
            if isinstance(m.get(name), list):
                raise check.fail(where, f"{name} is {m[name]!r}; expected one phrase")
        args = {"question": check.texts(where, "question", m["question"])[0],
                "given": check.texts(where, "given", m["given"])[0] if "given" in m else None,
                "correct": check.texts(where, "correct", m["correct"])[0]
                if "correct" in m else None}
    else:
        seconds = value.get("seconds") if isinstance(value, Mapping) else value
        args = {"seconds": check.number(where, "pause", seconds, low=0.0)}
        if args["seconds"] > 600:
            raise check.fail(where, f"pause is {seconds:g}; expected at most 600 seconds")
    return Step(number, kind, args)


def _find_file(name: str, script_dir: Path) -> Path | None:
    """A relative name is resolved against the script's own folder first; then, for older
    scripts, the working folder, the bundled scenes and the script's parent folder."""
    if Path(name).is_absolute():
        return Path(name) if Path(name).is_file() else None
    for candidate in (script_dir / name, Path(name), resolve_path(name),
                      script_dir.parent / name):
        if candidate.is_file():
            return candidate
    return None


def _source(check: _Checker, data: Mapping[str, Any]) -> tuple[str, str]:
    given = [k for k in ("scene", "cloud", "scanner", "source") if k in data]
    if len(given) != 1:
        what = "none" if not given else " and ".join(given)
        raise check.fail("source", f"found {what}; expected exactly one of scene: FILE, "
                                   "cloud: FILE or scanner: true")
    key = given[0]
    value = data[key]
    if key == "scanner" or value == "scanner":
        if key == "scanner" and value is not True:
            raise check.fail("scanner", f"scanner is {value!r}; expected scanner: true")
        return "scanner", "scanner"
    if not isinstance(value, str) or not value.strip():
        raise check.fail(key, f"{key} is {short(value)}; expected a file name")
    try:
        kind = source_kind(value)
    except InputError:
        kind = "?"
    expected = {"scene": "scene", "cloud": "file"}.get(key, kind)
    if kind != expected or kind == "?":
        what = ("a scene file (.yaml)" if key == "scene" else
                "a cloud file (.ply, .pcd, .xyz, .npy)" if key == "cloud" else
                "a scene file, a cloud file or scanner")
        raise check.fail(key, f"{short(value)} is not {what}")
    found = _find_file(value, check.path.parent)
    if found is None:
        raise check.fail(key, f"{value} does not exist; expected {key} to name a file, "
                              "relative to the working folder, the project or the script")
    return str(found), kind


def load_script(path: str | Path, config: Config) -> TrialScript:
    """Read and check a trial script.

    Args:
        path: the YAML file.
        config: the merged configuration (the key map decides which key names exist).

    Returns:
        The checked script.

    Raises:
        ScriptError: the file is missing, not YAML, or any part of it is wrong (one line).
    """
    p = Path(path)
    check = _Checker(p)
    data = read_yaml(p, ScriptError, what="trial script", prefix="trial script ",
                     expected="a trial script such as trials/find_open_door.yaml, a mapping "
                              "with name, scene and steps")
    if not isinstance(data, Mapping):
        raise check.fail("the file", "expected a mapping with name, scene and steps")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise check.fail(str(unknown[0]), f"unknown setting {unknown[0]!r}; expected "
                                          + ", ".join(TOP_KEYS))
    source, kind = _source(check, data)
    speech = data.get("speech")
    if speech is not None and speech not in SPEECH_BACKENDS:
        raise check.fail("speech", f"speech is {short(speech)}; expected one of "
                                   + ", ".join(SPEECH_BACKENDS))
    seed = data.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)
                             or not 0 <= seed <= 2**63 - 1):
        raise check.fail("seed", f"seed is {short(seed)}; expected a whole number from 0 to "
                                 f"{2**63 - 1}")
    may_fail = data.get("scans_may_fail", False)
    if not isinstance(may_fail, bool):
        raise check.fail("scans_may_fail", f"scans_may_fail is {short(may_fail)}; expected "
                                           "true or false")
    steps_raw = data.get("steps")
    if not isinstance(steps_raw, list) or not steps_raw:
        raise check.fail("steps", "expected a list of steps (key:, keys:, wait:, expect:, "
                                  "walk:, task:, pause:)")
    total = len(steps_raw)
    steps = tuple(_step(check, i, total, raw, config, kind)
                  for i, raw in enumerate(steps_raw, start=1))
    participant = data.get("participant")
    voice = data.get("voice")
    return TrialScript(path=p, name=str(data.get("name") or p.stem),
                       participant=None if participant is None else str(participant),
                       source=source, source_kind=kind,
                       voice=None if voice is None else str(voice), speech=speech, seed=seed,
                       steps=steps, description=str(data.get("description") or "").strip(),
                       scans_may_fail=may_fail)
