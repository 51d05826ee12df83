"""The elements list (``e``), as NVDA's: a choice of type and a filter on the items' names.

While it is open it takes the keys (:class:`ElementsList` is the session's modal mode): Tab,
left and right arrows choose the type (all, hazards, doors, windows, walls, objects), typing
filters by the items' names only ("door", "chair": never the digits of a distance), up and
down move, Enter goes to the item and closes the list, Escape closes it.
"""

from __future__ import annotations

from typing import Any

from app.console import browse
from app.console.actions import action
from app.console.core import SessionCore

TYPES = ("all", *browse.KINDS)
"""The list's types, in the order Tab goes through them."""


class ElementsList:
    """The open elements list: items, their names, the type, the filter and the selection."""

    def __init__(self, session: SessionCore, items: list[dict[str, Any]]) -> None:
        self.s = session
        self.items = items
        self.names = [session.phraser.label(i) for i in items]
        self.type = 0
        self.filter = ""
        self.shown = list(range(len(items)))
        self.selected = 0

    # -- state -------------------------------------------------------------------------

    def refilter(self) -> None:
        """The items of the chosen type whose name contains the filter."""
        kind = TYPES[self.type]
        of_type = [i for i, it in enumerate(self.items) if kind == "all" or it.get("kind") == kind]
        hits = set(browse.matches([self.names[i] for i in of_type], self.filter))
        self.shown = [i for k, i in enumerate(of_type) if k in hits]
        self.selected = 0

    def prompt(self) -> str:
        """The prompt line: names the filter."""
        return self.s.msg("console.prompt_list", filter=self.filter)

    def item_text(self) -> str:
        """The selected item, with its place in the list."""
        item = self.items[self.shown[self.selected]]
        return self.s.phraser.item(item, self.selected + 1, len(self.shown))

    def focus_event(self) -> None:
        """Log the selected item as focused."""
        if not self.shown:
            return
        item = self.items[self.shown[self.selected]]
        self.s.emit("focus", item=item.get("id"), kind=item.get("kind"), text=self.item_text())

    def _head(self) -> str:
        kind = TYPES[self.type]
        if self.filter.strip():
            return self.s.msg("console.list_filter", len(self.shown), text=self.filter)
        if kind == "all":
            return self.s.msg("console.list_open", len(self.shown))
        return self.s.msg("browsing.list_type", len(self.shown),
                          type=self.s.msg(f"browsing.types.{kind}"))

    def _say_state(self) -> None:
        if not self.shown:
            what = self.filter or self.s.msg(f"browsing.types.{TYPES[self.type]}")
            self.s.say(self.s.msg("console.list_none", text=what))
            return
        self.s.say_lines([self._head(), self.item_text()])
        self.focus_event()

    # -- keys --------------------------------------------------------------------------

    def key(self, name: str) -> None:
        """Act on one key while the list is open."""
        s = self.s
        if name == "escape":
            s.modal = None
            s.say(s.msg("console.list_closed"))
        elif name == "enter":
            if not self.shown:
                s.say(s.msg("console.list_none", text=self.filter))
                return
            item = self.items[self.shown[self.selected]]
            s.modal = None
            kind = str(item.get("kind"))
            same = browse.items_of(s.model, kind)
            i = next((k for k, it in enumerate(same) if it.get("id") == item.get("id")), 0)
            s.cursor[kind] = i
            s.focus(same[i], i + 1, len(same))
        elif name in ("up", "down"):
            if not self.shown:
                s.say(s.msg("console.list_none", text=self.filter))
                return
            self.selected = browse.step_index(self.selected, len(self.shown), name == "down")
            s.say(self.item_text())
            self.focus_event()
        elif name in ("tab", "right", "left", "s-tab"):
            self.type = (self.type + (-1 if name in ("left", "s-tab") else 1)) % len(TYPES)
            self.refilter()
            self._say_state()
        elif name == "backspace" or len(name) == 1 or name == "space":
            if name == "backspace":
                self.filter = self.filter[:-1]
            else:
                self.filter += " " if name == "space" else name
            self.refilter()
            self._say_state()


@action("elements_list")
def open_list(s: SessionCore) -> None:
    """``e``: open the elements list on every item."""
    if s.no_scan():
        return
    items = browse.all_items(s.model)
    if not items:
        s.say(s.msg("console.list_empty"))
        return
    lst = ElementsList(s, items)
    s.modal = lst
    s.say_lines([s.msg("console.list_open", len(items)), lst.item_text()])
    lst.focus_event()
