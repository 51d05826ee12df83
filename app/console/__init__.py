"""The accessible console: browse an analysed scan by keys, hear and read it line by line.

The logic (:class:`~app.console.session.ConsoleSession`) is separate from the thin terminal
front end (:class:`~app.console.lines.LineConsole`), so trial scripts drive the
same code headless: build a session with :func:`~app.console.session.build_session`, feed it
key names with ``handle_key``, and receive the trial-log events through ``on_event``.
"""

from app.console.announcer import Announcement, Announcer
from app.console.events import EventSink, JsonlEventLog, speech_listener
from app.console.session import ConsoleSession, build_session

__all__ = ["Announcement", "Announcer", "ConsoleSession", "EventSink", "JsonlEventLog",
           "build_session", "speech_listener"]
