"""The console session: the core (:mod:`app.console.core`) with every action registered.

:class:`ConsoleSession` is what the terminal front end drives: the plain line front end
(:mod:`app.console.lines`, with a prompt unless in screen-reader mode) feeds it the
keys the user presses, a trial runner feeds it the keys of a script. The actions live in
their own modules and are registered by name (:mod:`app.console.actions`); importing this
module registers them all, and :func:`build_session` checks the key map against them.

Typical headless use::

    session = build_session(config, "scenes/seminar_room.yaml", on_event=log)
    session.start()                # says the source, scans, hazards first, then the summary
    session.handle_key("h")        # next hazard
    session.walk(forward=1.0)      # in a simulated scene
    session.close("script done")
"""

from __future__ import annotations

from typing import Any

from app.config import Config
from app.console import continuous, elements, guiding, moves, nav
from app.console.actions import ACTIONS, check_key_map
from app.console.announcer import Announcer, Mode, Printer
from app.console.core import SessionCore, save_setting
from app.console.events import EventSink, speech_listener
from app.console.surveyors import SourceSurveyor, Surveyor
from app.phrasing import Phraser
from app.speech import Backend, NoneBackend, make_speaker

ACTION_MODULES = (nav, elements, moves, guiding, continuous)
"""The modules whose actions a session has (imported for their registrations)."""


class ConsoleSession(SessionCore):
    """The core with guidance wired in (see :class:`~app.console.core.SessionCore`).

    Takes the core's arguments (config, announcer, surveyor; phraser, on_event, sleep).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.guide = guiding.Guide(self)
        self.after_walk.append(self.guide.after_step)
        self.on_close.append(self.guide.close)
        self.continuous = continuous.Continuous(self)

    def details_text(self, item: dict[str, Any]) -> str:
        """The Enter key's phrase: the item, its state and its sizes."""
        return nav.details_text(self, item)


def build_session(config: Config, source: str | None = None, *,
                  surveyor: Surveyor | None = None, on_event: EventSink | None = None,
                  backend: Backend | None = None, printer: Printer | None = None,
                  mode: Mode | None = None, save_settings: bool = False) -> ConsoleSession:
    """A session wired up: speaker (its events to ``on_event``), announcer, surveyor.

    With the ``text`` speech backend nothing is spoken twice: the announcer prints each line
    once (also in speech-only mode) and the speaker only times it.

    Args:
        config: the merged configuration.
        source: a scene file, a cloud file or ``scanner`` (ignored when ``surveyor`` is given;
            default: the configured default scene).
        surveyor: where scans come from (default: a :class:`SourceSurveyor` on ``source``).
        on_event: receives every trial-log event.
        backend: a speech backend to use instead of ``speech.backend`` (tests: a recorder).
        printer: writes one printed line (default: stdout).
        mode: overrides ``console.mode``.
        save_settings: keep the user's changes (the speech rate) in their settings file for
            the next session (the console does; a trial does not).

    Returns:
        The session; call :meth:`ConsoleSession.start`, then feed it keys.

    Raises:
        InputError: a key of ``console.keys`` is bound to no action (exit status 2).
    """
    check_key_map(config.console.keys)
    if surveyor is None:
        from app.sources import default_source

        surveyor = SourceSurveyor(source or default_source(config), config)
    text_only = backend is None and config.speech.backend == "text"
    if text_only:
        backend = NoneBackend()
    listener = speech_listener(on_event) if on_event is not None else None
    speaker = make_speaker(config, listener=listener, backend=backend)
    phraser = Phraser.from_config(config.speech)
    announcer = Announcer(speaker, mode or config.console.mode, printer=printer,
                          join=phraser.message("console.join"),
                          history_size=config.console.history_size, force_print=text_only)
    session = ConsoleSession(config, announcer, surveyor, phraser=phraser, on_event=on_event)
    if save_settings:
        session.save_setting = save_setting
    if isinstance(surveyor, SourceSurveyor):
        surveyor.on_sweep = lambda fraction: session.say(
            session.msg("console.sweep", round(fraction * 100)), "progress")
    return session


__all__ = ["ACTIONS", "ConsoleSession", "build_session"]
