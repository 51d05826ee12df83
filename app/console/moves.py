"""The walking actions of a simulated scene: the arrow keys step and turn the user."""

from __future__ import annotations

from app.console.actions import action
from app.console.core import SessionCore


@action("step_forward")
def step_forward(s: SessionCore) -> None:
    """Up arrow: one step forward (refused when the floor ahead is not seen)."""
    s.walk(forward=s.config.console.step_m)


@action("step_back")
def step_back(s: SessionCore) -> None:
    """Down arrow: one step back."""
    s.walk(forward=-s.config.console.step_m)


@action("turn_left")
def turn_left(s: SessionCore) -> None:
    """Left arrow: turn left."""
    s.walk(turn=s.config.console.turn_deg)


@action("turn_right")
def turn_right(s: SessionCore) -> None:
    """Right arrow: turn right."""
    s.walk(turn=-s.config.console.turn_deg)
