"""The browsing actions: next and previous by kind and by level, details, around me, ahead,
repeat, history line by line, speech rate, help, learn mode, scan and quit.

Each is registered by name (:mod:`app.console.actions`) and takes the session. Going past the
last item says so and wraps to the top ("No next hazard. Top. Stairs down ..."), as NVDA and
Orca do; the history is walked one line at a time.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from app.console import browse
from app.console.actions import ActionFn, action, register
from app.console.core import SessionCore

RATE_LIMITS = (80, 450)
KIND_WORDS = ("hazard", "door", "window", "wall", "object")


def wrap_lead(s: SessionCore, what: str, forward: bool) -> list[str]:
    """What is said before an item when browsing wrapped past the end (or the start)."""
    edge = s.msg("browsing.top" if forward else "browsing.bottom")
    if s.config.console.wrap_cue == "short":
        return [edge]
    return [s.msg(f"browsing.{'no_next' if forward else 'no_previous'}.{what}"), edge]


def step(s: SessionCore, key: str, items: list[dict[str, Any]], forward: bool,
         what: str) -> None:
    """Move the cursor ``key`` over ``items`` and say the item, telling when it wrapped."""
    total = len(items)
    cur = s.cursor.get(key)
    lead: list[str] = []
    if cur is None or cur >= total:
        i = 0 if forward else total - 1
    elif forward and cur == total - 1:
        i, lead = 0, wrap_lead(s, what, True)
    elif not forward and cur == 0:
        i, lead = total - 1, wrap_lead(s, what, False)
    else:
        i = cur + (1 if forward else -1)
    s.cursor[key] = i
    s.focus(items[i], i + 1, total, lead, "wrap" if s.config.console.earcons else "")


def step_kind(s: SessionCore, kind: str, forward: bool) -> None:
    """``h`` / ``H`` and the like: the next or previous item of one kind."""
    if s.no_scan():
        return
    items = browse.items_of(s.model, kind)
    if not items:
        s.say(s.phraser.error(f"no_{kind}s"))
        return
    step(s, kind, items, forward, kind)


def level(s: SessionCore, number: int, forward: bool = True) -> None:
    """``1`` ... ``6`` (next) and Shift+``1`` ... ``6`` (previous) of a level."""
    if s.no_scan():
        return
    items = browse.level_items(s.model, number) if number in browse.LEVELS else []
    if not items:
        s.say(s.msg("console.no_level", number))
        return
    step(s, f"level_{number}", items, forward, "item")


def _kind_action(kind: str, forward: bool) -> ActionFn:
    def run(s: SessionCore) -> None:
        step_kind(s, kind, forward)
    return run


def _level_action(number: int, forward: bool) -> ActionFn:
    def run(s: SessionCore) -> None:
        level(s, number, forward)
    return run


def _register_steps() -> None:
    for kind in KIND_WORDS:
        for forward in (True, False):
            register(f"{'next' if forward else 'previous'}_{kind}", _kind_action(kind, forward))
    for number in browse.LEVELS:
        register(f"level_{number}", _level_action(number, True))
        register(f"previous_level_{number}", _level_action(number, False))


_register_steps()


@action("details")
def details(s: SessionCore) -> None:
    """Enter: the current item, its state and its sizes."""
    if s.current is None:
        s.say(s.msg("console.nothing_selected"))
        return
    s.say(details_text(s, s.current))


def details_text(s: SessionCore, item: dict[str, Any]) -> str:
    """The Enter key's phrase: the item, its state and its sizes."""
    parts = [s.phraser.details(item)]
    size = item.get("size")
    if item.get("kind") == "object" and isinstance(size, list | tuple) and len(size) == 3:
        length, width, height = (s.phraser.size(v) for v in size)
        parts.append(s.msg("console.size", length=length, width=width, height=height))
    if item.get("kind") == "wall" and isinstance(item.get("length"), int | float):
        parts.append(s.msg("console.length",
                           distance=s.phraser.size(item["length"])))
    return s.msg("separator").join(parts)


@action("around_me", interrupts=False)
def around_me(s: SessionCore) -> None:
    """Space: one item per quadrant; Space again while it is being said stops it."""
    speaker = s.announcer.speaker
    last = s.announcer.last
    if (last is not None and last.tag == "around_me" and speaker is not None
            and s.announcer.speaks and not speaker.wait_idle(0)):
        s.announcer.hush()
        return
    s.announcer.hush()
    if s.no_scan():
        return
    lines = []
    for q, item in browse.around(s.model).items():
        name = s.msg(f"console.quadrant.{q}")
        if item is None:
            lines.append(s.msg("console.around_empty", quadrant=name))
        else:
            lines.append(s.msg("console.around_item", quadrant=name, item=s.phraser.item(item)))
    s.announcer.announce_lines(lines, "browse", tag="around_me")


@action("ahead")
def ahead(s: SessionCore) -> None:
    """``a``: up to five things ahead, nearest first."""
    if s.no_scan():
        return
    items = browse.ahead(s.model)
    if not items:
        s.say(s.msg("console.ahead_none"))
        return
    lines = [s.msg("console.ahead_count", len(items))]
    lines += [s.phraser.item(it, i + 1, len(items)) for i, it in enumerate(items)]
    s.say_lines(lines)


@action("repeat")
def repeat(s: SessionCore) -> None:
    """``r``: the last message again."""
    last = s.announcer.last
    if last is None:
        s.say(s.msg("console.nothing_to_repeat"))
        return
    s.say_lines(last.lines, remember=False)


def _history_line(s: SessionCore, back: bool) -> None:
    lines = [line for a in s.announcer.history for line in a.lines]
    if not lines:
        s.say(s.msg("console.nothing_to_repeat"))
        return
    total = len(lines)
    pos = s.history_pos
    lead: list[str] = []
    if pos is None or pos >= total:
        pos = total - 1 if back else 0
        if not back:
            lead = [s.msg("browsing.top")]
    elif back and pos == 0:
        lead = [s.msg("browsing.history_top")]
    elif not back and pos == total - 1:
        lead = [s.msg("browsing.history_end")]
    else:
        pos += -1 if back else 1
    s.history_pos = pos
    text = s.msg("browsing.history_line", text=lines[pos].rstrip("."), index=pos + 1,
                 total=total)
    s.say_lines([*lead, text], remember=False)


@action("history")
def history_back(s: SessionCore) -> None:
    """``R``: one line further back in the history (the newest first)."""
    _history_line(s, back=True)


@action("history_forward")
def history_forward(s: SessionCore) -> None:
    """One line forward in the history."""
    _history_line(s, back=False)


@action("stop_speech", interrupts=False)
def stop_speech(s: SessionCore) -> None:
    """Escape: stop speech now (warnings too: the user asked)."""
    s.announcer.stop()


def _rate(s: SessionCore, sign: int) -> None:
    speaker = s.announcer.speaker
    if speaker is None:
        return
    voice = speaker.voice
    lo, hi = RATE_LIMITS
    rate = max(lo, min(hi, voice.rate + sign * s.config.console.rate_step_wpm))
    speaker.set_voice(dataclasses.replace(voice, rate=rate))
    if s.save_setting is None:
        s.say(s.msg("console.rate", rate))
    else:       # kept for the next session, and said so
        saved = s.save_setting("speech.rate_wpm", rate)
        s.say(s.msg("console.rate_saved" if saved else "console.rate_not_saved", rate))


@action("faster")
def faster(s: SessionCore) -> None:
    """``+``: faster speech."""
    _rate(s, +1)


@action("slower")
def slower(s: SessionCore) -> None:
    """``-``: slower speech."""
    _rate(s, -1)


@action("help")
def help_(s: SessionCore) -> None:
    """``?``: every key and what it does."""
    lines = [s.msg("console.help", len(s.keys))]
    lines += [s.msg("console.key_line", keyname=s.key_label(k), action=s.action_label(a))
              for k, a in s.keys.items()]
    s.say_lines(lines)


@action("learn")
def learn(s: SessionCore) -> None:
    """``k``: learn mode on, until ``k`` again: every key says what it does."""
    s.learn = not s.learn
    s.say(s.msg("console.learn_on") if s.learn else s.msg("browsing.learn_off"))


@action("scan")
def scan(s: SessionCore) -> None:
    """``s``: scan again."""
    s.scan()


@action("quit")
def quit_(s: SessionCore) -> None:
    """``q``: say goodbye and end."""
    s.say(s.msg("console.goodbye"), "info")
    s.done = True
