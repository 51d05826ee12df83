"""The priority queue's rules, with a fake clock: no threads, no sleeps."""

from __future__ import annotations

import pytest

from app.speech.queue import SpeechQueue


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture
def q(clock: FakeClock) -> SpeechQueue:
    return SpeechQueue(clock, merge_window_s=2.0)


def submit(q: SpeechQueue, text: str, priority: str = "info", **kw):
    return q.submit(q.make(text, priority, **kw))  # type: ignore[arg-type]


def speak_next(q: SpeechQueue) -> str | None:
    msg, _ = q.next()
    return None if msg is None else msg.text


def drain(q: SpeechQueue) -> list[str]:
    said = []
    while (msg := q.next()[0]) is not None:
        said.append(msg.text)
        q.finish(msg, completed=True)
    return said


@pytest.mark.parametrize("speaking", ["warning", "info", "browse", "progress"])
def test_urgent_interrupts_anything_but_urgent_and_clears_the_queue(q, speaking):
    submit(q, "speaking now", speaking)
    current = q.next()[0]
    submit(q, "queued info", "info")
    submit(q, "queued browse", "browse")
    submit(q, "queued warning", "warning")
    out = submit(q, "Step down, 1 metre, 12 o'clock", "urgent")
    assert out.accepted
    assert out.interrupt is current and current.interrupted
    assert sorted(m.text for m in out.dropped) == ["queued browse", "queued info",
                                                   "queued warning"]
    q.finish(current, completed=False)
    assert drain(q) == ["Step down, 1 metre, 12 o'clock"]


def test_urgent_does_not_cut_off_another_urgent_but_goes_next(q):
    submit(q, "Drop-off, 1 metre, 12 o'clock", "urgent")
    first = q.next()[0]
    submit(q, "some info", "info")
    out = submit(q, "Step down, 40 centimetres, 3 o'clock", "urgent")
    assert out.interrupt is None and not first.interrupted
    assert [m.text for m in out.dropped] == ["some info"]
    q.finish(first, completed=True)
    assert drain(q) == ["Step down, 40 centimetres, 3 o'clock"]


def test_browse_interrupts_browse_and_the_latest_key_wins(q):
    submit(q, "Chair, 1 metre, 12 o'clock", "browse")
    current = q.next()[0]
    submit(q, "Table, 2 metres, 3 o'clock", "browse")
    out = submit(q, "Door, 4 metres, 9 o'clock", "browse")
    assert out.interrupt is current
    assert [m.text for m in out.dropped] == ["Table, 2 metres, 3 o'clock"]
    q.finish(current, completed=False)
    assert drain(q) == ["Door, 4 metres, 9 o'clock"]


def test_browse_interrupts_progress_but_not_info_or_warning(q):
    submit(q, "Scanning, 50 percent", "progress")
    current = q.next()[0]
    assert submit(q, "Chair", "browse").interrupt is current
    q.finish(current, completed=False)
    q.next()
    q.finish(q.current, completed=True)
    for priority in ("info", "warning"):
        submit(q, f"a {priority}", priority)
        speaking = q.next()[0]
        assert submit(q, f"browse during {priority}", "browse").interrupt is None
        assert not speaking.interrupted
        q.finish(speaking, completed=True)
        assert drain(q) == [f"browse during {priority}"]


def test_scan_results_and_errors_queue_in_order(q):
    submit(q, "Chair", "browse")
    current = q.next()[0]
    for text in ("Scan done: 2 hazards, 4 walls, 2 doors, 6 objects", "No floor found",
                 "Scan failed"):
        out = submit(q, text, "info")
        assert out.accepted and out.interrupt is None and out.dropped == []
    q.finish(current, completed=True)
    assert drain(q) == ["Scan done: 2 hazards, 4 walls, 2 doors, 6 objects",
                        "No floor found", "Scan failed"]


def test_queue_order_follows_priority(q):
    submit(q, "speaking", "info")
    current = q.next()[0]
    submit(q, "progress", "progress")
    submit(q, "browse", "browse")
    submit(q, "info", "info")
    submit(q, "warning", "warning")
    q.finish(current, completed=True)
    assert drain(q) == ["warning", "info", "browse", "progress"]


def test_progress_is_dropped_while_something_speaks_except_the_last(q):
    submit(q, "Scan done", "info")
    current = q.next()[0]
    for pct in (10, 20, 30, 100):
        out = submit(q, f"{pct} percent", "progress")
        assert out.interrupt is None
    assert [m.text for m in q.pending] == ["100 percent"]
    q.finish(current, completed=True)
    assert drain(q) == ["100 percent"]


def test_progress_when_silent_speaks_at_once(q):
    submit(q, "10 percent", "progress")
    assert speak_next(q) == "10 percent"


def test_a_warning_no_longer_true_is_dropped_when_its_turn_comes(q):
    still = {"w1": True, "w2": True}
    submit(q, "speaking", "info")
    current = q.next()[0]
    submit(q, "Step up, 2 metres, 12 o'clock", "warning", still_true=lambda: still["w1"])
    submit(q, "Ramp down, 3 metres, 9 o'clock", "warning", still_true=lambda: still["w2"])
    still["w1"] = False
    q.finish(current, completed=True)
    msg, stale = q.next()
    assert [m.text for m in stale] == ["Step up, 2 metres, 12 o'clock"]
    assert msg is not None and msg.text == "Ramp down, 3 metres, 9 o'clock"


def test_a_still_true_check_that_raises_drops_the_message(q):
    def broken() -> bool:
        raise RuntimeError("model gone")

    submit(q, "Overhang", "warning", still_true=broken)
    msg, stale = q.next()
    assert msg is None and [m.text for m in stale] == ["Overhang"]


def test_repeats_within_the_merge_window_are_merged(q, clock):
    assert submit(q, "Step down, 1 metre, 12 o'clock", "warning").accepted
    assert not submit(q, "Step down, 1 metre, 12 o'clock", "warning").accepted  # queued
    msg = q.next()[0]
    clock.now += 1.0
    assert not submit(q, "Step down, 1 metre, 12 o'clock", "warning").accepted  # speaking
    clock.now += 1.0
    q.finish(msg, completed=True)
    clock.now += 1.9
    assert not submit(q, "Step down, 1 metre, 12 o'clock", "warning").accepted  # just said
    clock.now += 0.2
    assert submit(q, "Step down, 1 metre, 12 o'clock", "warning").accepted  # window over
    assert len(q.pending) == 1


def test_merging_needs_the_same_text_and_priority(q):
    assert submit(q, "Step down", "warning").accepted
    assert submit(q, "Step up", "warning").accepted
    assert submit(q, "Step down", "info").accepted


def test_a_cut_off_message_is_not_merged_with_its_repeat(q, clock):
    submit(q, "Chair", "info")
    msg = q.next()[0]
    q.stop()
    q.finish(msg, completed=False)
    clock.now += 0.5
    assert submit(q, "Chair", "info").accepted


def test_browse_is_never_merged_unless_asked(q):
    submit(q, "Chair, 1 metre, 12 o'clock", "browse")
    q.finish(q.next()[0], completed=True)
    assert submit(q, "Chair, 1 metre, 12 o'clock", "browse").accepted
    assert not submit(q, "Chair, 1 metre, 12 o'clock", "browse", merge=True).accepted


def test_merge_window_zero_merges_only_what_is_waiting(clock):
    q = SpeechQueue(clock, merge_window_s=0.0)
    submit(q, "x", "info")
    q.finish(q.next()[0], completed=True)
    assert submit(q, "x", "info").accepted


def test_stop_clears_everything_and_cuts_off_the_current(q):
    submit(q, "a", "info")
    current = q.next()[0]
    submit(q, "b", "warning")
    cut, dropped = q.stop()
    assert cut is current and current.interrupted
    assert [m.text for m in dropped] == ["b"]
    q.finish(current, completed=False)
    assert q.idle


def test_unknown_priority_is_refused(q):
    with pytest.raises(ValueError, match="priority"):
        q.make("x", "shout")  # type: ignore[arg-type]
