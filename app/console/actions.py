"""The console's actions, registered by name, and the check of the key map against them.

Every action of ``console.keys`` is a function of the session registered here with
:func:`action` by the module that implements it (``nav``, ``elements``, ``moves``,
``guiding``); :mod:`app.console.session` imports those modules, so the registry is complete
once a session can be built. :func:`check_key_map` runs when a session is built (the start of
``guidedog browse`` and of every trial): a key bound to a name that is not an action is one
line and exit status 2 (:class:`~app.errors.InputError`), not a surprise when the key is
pressed.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from app.errors import InputError

ActionFn = Callable[[Any], None]
"""An action: called with the session."""


@dataclass(frozen=True)
class Action:
    """One named action of the key map.

    Attributes:
        name: the name ``console.keys`` binds a key to (``next_hazard``).
        run: does it, given the session.
        interrupts: a key bound to it cuts off information speech first (every browse
            action; not ``stop_speech`` or ``learn``, which act on speech themselves).
    """

    name: str
    run: ActionFn
    interrupts: bool = True


ACTIONS: dict[str, Action] = {}
"""The registry: action name -> :class:`Action` (filled as the action modules import)."""


def register(name: str, run: ActionFn, *, interrupts: bool = True) -> None:
    """Register one action under ``name``.

    Raises:
        ValueError: the name is taken by another function.
    """
    old = ACTIONS.get(name)
    if old is not None and old.run is not run:
        raise ValueError(f"console action {name!r} registered twice")
    ACTIONS[name] = Action(name, run, interrupts)


def action(name: str, *, interrupts: bool = True) -> Callable[[ActionFn], ActionFn]:
    """Decorator: register the decorated function as the action ``name``."""
    def deco(fn: ActionFn) -> ActionFn:
        register(name, fn, interrupts=interrupts)
        return fn
    return deco


def check_key_map(keys: Mapping[str, str], where: str = "console.keys") -> None:
    """Check that every key is bound to a registered action.

    Args:
        keys: key name -> action name.
        where: how to name the key map in the message.

    Raises:
        InputError: one line naming the first wrong binding, the nearest action name and
            where to see them all.
    """
    for key, name in keys.items():
        if not isinstance(name, str) or name not in ACTIONS:
            near = difflib.get_close_matches(str(name), sorted(ACTIONS), n=1)
            hint = f"did you mean {near[0]!r}? " if near else ""
            raise InputError(f"{where}: key {key!r} is bound to {name!r}, which is not an "
                             f"action; {hint}expected one of " + ", ".join(sorted(ACTIONS)))


__all__ = ["ACTIONS", "Action", "action", "check_key_map", "register"]
