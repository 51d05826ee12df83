"""Pictures for the sighted people around the user: the floor map of one scan (the paper's
Fig. 5) with what was found on it, drawn with matplotlib.

The map is seen from above with the way the scanner faces (12 o'clock) at the top: obstacles
black, walkable floor white, floor not seen grey (as in the paper's Fig. 5), hazard cells red;
then, each labelled with its scene-model id so that a researcher can match the picture to
the log and to what was said, the walls, doors (open or closed), windows, hazards (their
outline hatched: colour is never the only sign) and objects (their footprint), the scanner,
and a route when one is given. A legend names every mark; the axes are in metres. The picture
is cropped to what the scan saw.

It reads only the scene model (``scene-model.md``: its ``grid`` and items), so a saved model
draws the same as a fresh one. Same model, same picture, byte for byte.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from app.errors import InputError

CELL_COLOURS = {".": "#ffffff", "#": "#000000", "!": "#d62728", "?": "#bdbdbd"}
"""Fig. 5's colours: walkable white, obstacle black, not seen grey; a hazard cell red."""
MARGIN_M = 0.4
DPI = 110
LABEL_OFFSETS = ((7, 7), (7, -7), (-7, 7), (-7, -7), (7, 19), (7, -19), (-7, 19), (-7, -19),
                 (7, 31), (7, -31), (-7, 31), (-7, -31), (20, 0), (-20, 0))
"""Where a label may go beside its mark (points), tried in turn until it covers no other."""
METADATA = {"Software": "guidedog"}
"""Fixed PNG metadata: the same model gives the same bytes on any matplotlib version."""

WALL, DOOR_OPEN, DOOR_CLOSED, WINDOW = "#1f4e9c", "#2ca02c", "#e07b00", "#17becf"
HAZARD, OBJECT, SCANNER, ROUTE = "#d62728", "#7b3294", "#0057e7", "#00a651"


def _plot_xy(x: float, y: float) -> tuple[float, float]:
    """User frame (x ahead, y left) to the picture's axes (right, ahead)."""
    return -float(y), float(x)


def _points(points: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    arr = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([-arr[:, 1], arr[:, 0]])


def _footprint(item: Mapping[str, Any]) -> np.ndarray | None:
    """An object's rectangle (user frame) from its centre, size and yaw."""
    size, centre = item.get("size"), item.get("center")
    if not size or not centre or len(size) < 2:
        return None
    yaw = math.radians(float(item.get("yaw_deg", 0.0)))
    u = np.array([math.cos(yaw), math.sin(yaw)]) * float(size[0]) / 2
    v = np.array([-math.sin(yaw), math.cos(yaw)]) * float(size[1]) / 2
    c = np.asarray(centre[:2], dtype=np.float64)
    return np.array([c - u - v, c + u - v, c + u + v, c - u + v])


def _words(item: Mapping[str, Any], kind: str) -> str:
    """The label: the id and, in plain words, what it is."""
    ident = str(item.get("id", kind))
    if kind == "hazard":
        what = str(item.get("object_class") or item.get("type", "")).replace("_", " ")
        if item.get("object_class"):
            what = f"{str(item.get('type', '')).replace('_', ' ')}: {what}"
        return f"{ident} {what}"
    if kind == "object":
        return f"{ident} {item.get('class', 'object')}"
    if kind == "door":
        return f"{ident} {item.get('state', '')}".strip()
    return ident


def _extent(model: Mapping[str, Any], route: Sequence[Sequence[float]] | None) -> tuple[
        float, float, float, float]:
    """Picture bounds (left, right, bottom, top) around the seen cells, the items, the scanner
    and the route."""
    xs: list[float] = [0.0]
    ys: list[float] = [0.0]

    def add(points: np.ndarray) -> None:
        if len(points):
            xs.extend(points[:, 0].tolist())
            ys.extend(points[:, 1].tolist())

    grid = model.get("grid")
    if grid and grid.get("rows"):
        res = float(grid["resolution"])
        ox, oy = (float(v) for v in grid["origin"])
        rows = grid["rows"]
        add(_points([[ox, oy], [ox + len(rows[0]) * res, oy + len(rows) * res]]))
    for w in model.get("walls") or ():
        add(_points([w["start"], w["end"]]))
    for kind in ("doors", "windows", "objects"):
        for it in model.get(kind) or ():
            if it.get("center"):
                add(_points([it["center"][:2]]))
    for h in model.get("hazards") or ():
        add(_points(h.get("region") or [h["position"]]))
    if route:
        add(_points(route))
    return (min(xs) - MARGIN_M, max(xs) + MARGIN_M, min(ys) - MARGIN_M, max(ys) + MARGIN_M)


def map_figure(model: Mapping[str, Any], *, route: Sequence[Sequence[float]] | None = None,
               route_label: str = "route", title: str = "") -> Any:
    """The floor map of one scene model as a matplotlib figure (not drawn on any screen).

    Args:
        model: a scene model (its ``grid``, walls, doors, windows, hazards, objects).
        route: waypoints in the user frame, from the user, or None.
        route_label: what the legend calls the route ("route to door-1").
        title: the picture's title.

    Returns:
        A :class:`matplotlib.figure.Figure`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon

    left, right, bottom, top = _extent(model, route)
    width, height = right - left, top - bottom
    scale = min(10.0 / max(width, 1e-6), 9.0 / max(height, 1e-6), 1.6)
    fig = Figure(figsize=(max(4.5, width * scale) + 3.4, max(4.0, height * scale) + 1.0),
                 dpi=DPI)
    ax = fig.add_axes((0.08, 0.08, 0.62, 0.84))
    ax.set_facecolor(CELL_COLOURS["?"])
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)
    ax.set_aspect("equal")
    ax.apply_aspect()
    renderer = FigureCanvasAgg(fig).get_renderer()
    placed: list[Any] = []

    grid = model.get("grid")
    if grid and grid.get("rows"):
        codes = {ch: k for k, ch in enumerate(CELL_COLOURS)}
        rows = grid["rows"]
        cells = np.array([[codes.get(ch, 3) for ch in row] for row in rows], dtype=np.int8)
        res = float(grid["resolution"])
        ox, oy = (float(v) for v in grid["origin"])
        image = cells.T[:, ::-1]            # picture rows along x (ahead), columns along -y
        ax.imshow(image, origin="lower", interpolation="nearest",
                  cmap=ListedColormap(list(CELL_COLOURS.values())),
                  norm=BoundaryNorm(np.arange(-0.5, 4.5), 4),
                  extent=(-(oy + len(rows) * res), -oy, ox, ox + len(rows[0]) * res))

    def label(text: str, xy: tuple[float, float], colour: str) -> None:
        """A label beside its mark, moved to the first nearby place no other label covers."""
        note = None
        for dx, dy in LABEL_OFFSETS:
            if note is not None:
                note.remove()
            note = ax.annotate(text, xy, xytext=(dx, dy), textcoords="offset points",
                               fontsize=8, color="#111111", zorder=6,
                               ha="left" if dx >= 0 else "right", va="center",
                               bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": colour,
                                     "alpha": 0.9})
            box = note.get_window_extent(renderer).expanded(1.05, 1.15)
            if not any(box.overlaps(other) for other in placed):
                break
        assert note is not None
        placed.append(note.get_window_extent(renderer))

    for w in model.get("walls") or ():
        pts = _points([w["start"], w["end"]])
        ax.plot(pts[:, 0], pts[:, 1], color=WALL, linewidth=3, solid_capstyle="butt",
                zorder=3)
        label(_words(w, "wall"), tuple(pts.mean(axis=0)), WALL)
    for h in model.get("hazards") or ():
        region = h.get("region") or []
        if len(region) >= 3:
            ax.add_patch(Polygon(_points(region), closed=True, fill=False, hatch="///",
                                 edgecolor=HAZARD, linewidth=1.5, zorder=4))
        p = _plot_xy(*h["position"][:2])
        ax.plot(*p, marker="X", color=HAZARD, markersize=9, markeredgecolor="white",
                zorder=5)
        label(_words(h, "hazard"), p, HAZARD)
    for o in model.get("objects") or ():
        rect = _footprint(o)
        if rect is not None:
            ax.add_patch(Polygon(_points(rect), closed=True, fill=False, edgecolor=OBJECT,
                                 linewidth=1.5, linestyle="--", zorder=4))
        p = _plot_xy(*o["center"][:2])
        ax.plot(*p, marker="o", color=OBJECT, markersize=5, zorder=5)
        label(_words(o, "object"), p, OBJECT)
    for d in model.get("doors") or ():
        p = _plot_xy(*d["center"][:2])
        colour = DOOR_OPEN if d.get("state") == "open" else DOOR_CLOSED
        ax.plot(*p, marker="s", color=colour, markersize=10, markeredgecolor="black",
                zorder=5)
        label(_words(d, "door"), p, colour)
    for win in model.get("windows") or ():
        p = _plot_xy(*win["center"][:2])
        ax.plot(*p, marker="D", color=WINDOW, markersize=8, markeredgecolor="black",
                zorder=5)
        label(_words(win, "window"), p, WINDOW)
    if route and len(route) >= 2:
        pts = _points(route)
        ax.plot(pts[:, 0], pts[:, 1], color=ROUTE, linewidth=2.5, linestyle="-", zorder=5)
        ax.annotate("", pts[-1], xytext=pts[-2], zorder=5,
                    arrowprops={"arrowstyle": "-|>", "color": ROUTE, "lw": 2.5})
        label(route_label, tuple(pts[len(pts) // 2]), ROUTE)
    ax.plot(0, 0, marker="^", color=SCANNER, markersize=13, markeredgecolor="white",
            zorder=7)
    label("scanner (faces up)", (0.0, 0.0), SCANNER)

    ax.set_xticks(np.arange(math.ceil(left), math.floor(right) + 1))
    ax.set_yticks(np.arange(math.ceil(bottom), math.floor(top) + 1))
    ax.grid(True, color="#888888", linewidth=0.4, alpha=0.6)
    ax.set_xlabel("metres to the right of the scanner")
    ax.set_ylabel("metres ahead of the scanner")
    if title:
        ax.set_title(title, fontsize=11)
    handles = [
        Patch(facecolor=CELL_COLOURS["."], edgecolor="black", label="walkable floor"),
        Patch(facecolor=CELL_COLOURS["#"], label="obstacle"),
        Patch(facecolor=CELL_COLOURS["?"], edgecolor="black", label="not seen"),
        Patch(facecolor=CELL_COLOURS["!"], edgecolor=HAZARD, label="hazard cells"),
        Patch(facecolor="none", edgecolor=HAZARD, hatch="///", label="hazard (id, type)"),
        Line2D([], [], color=WALL, linewidth=3, label="wall"),
        Line2D([], [], color=DOOR_OPEN, marker="s", linestyle="", markersize=9,
               markeredgecolor="black", label="open door"),
        Line2D([], [], color=DOOR_CLOSED, marker="s", linestyle="", markersize=9,
               markeredgecolor="black", label="closed door"),
        Line2D([], [], color=WINDOW, marker="D", linestyle="", markersize=8,
               markeredgecolor="black", label="window"),
        Line2D([], [], color=OBJECT, linestyle="--", label="object (id, class)"),
        Line2D([], [], color=SCANNER, marker="^", linestyle="", markersize=11,
               label="scanner"),
    ]
    if route and len(route) >= 2:
        handles.append(Line2D([], [], color=ROUTE, linewidth=2.5, label=route_label))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize=9,
              frameon=True, title="Legend")
    return fig


def save_figure(fig: Any, path: str | Path, what: str = "picture") -> None:
    """Write a figure as PNG (Agg, no screen needed), one line on failure.

    Raises:
        InputError: the file cannot be written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    try:
        fig.savefig(str(path), format="png", metadata=METADATA, bbox_inches="tight",
                    pad_inches=0.15)
    except OSError as exc:
        raise InputError(f"{path}: cannot write the {what} ({exc.strerror or exc}); expected "
                         "a writable .png path") from None


def write_map(path: str | Path, model: Mapping[str, Any], *,
              route: Sequence[Sequence[float]] | None = None, route_label: str = "route",
              title: str = "") -> None:
    """Draw the floor map of ``model`` (see :func:`map_figure`) into the PNG ``path``.

    Raises:
        InputError: the model has no floor map, or the file cannot be written.
    """
    grid = model.get("grid")
    if not grid or not grid.get("rows"):
        raise InputError(f"{path}: no floor was found, so there is no map to draw")
    save_figure(map_figure(model, route=route, route_label=route_label, title=title), path,
                "map")
