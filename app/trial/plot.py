"""A study's figures as one picture: task times and collisions per participant
(``guidedog trial --summary LOG... --plot FILE.png``), from the summary's rows.

Left, every task's time in seconds, one group of bars per participant and one bar per task
(a task not done is drawn hatched and marked "not done", so colour is never the only sign);
right, each participant's collisions and falls over all their sessions, stacked. The numbers
are written on the bars.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from app.maps import save_figure
from app.trial.summary import Row

TASK_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                "#bcbd22")


def _who(row: Row) -> str:
    return row.participant or "anonymous"


def study_figure(rows: list[Row]) -> Any:
    """The figure of :func:`write_study` (not drawn on any screen)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    people = sorted({_who(r) for r in rows})
    tasks = sorted({r.task for r in rows if r.task != "whole session"})
    times: dict[tuple[str, str], list[Row]] = defaultdict(list)
    for r in rows:
        if r.task != "whole session":
            times[(_who(r), r.task)].append(r)
    bumps = {p: sum(r.collisions for r in rows if r.task == "whole session" and _who(r) == p)
             for p in people}
    falls = {p: sum(r.falls for r in rows if r.task == "whole session" and _who(r) == p)
             for p in people}

    fig = Figure(figsize=(max(8.0, 3.0 + 1.6 * len(people)) + 4.0, 6.0), dpi=110)
    left = fig.add_axes((0.07, 0.28, 0.55, 0.64))
    right = fig.add_axes((0.72, 0.28, 0.25, 0.64))
    width = 0.8 / max(1, len(tasks))
    handles = []
    for k, task in enumerate(tasks):
        colour = TASK_COLOURS[k % len(TASK_COLOURS)]
        handles.append(Patch(facecolor=colour, label=task))
        for i, person in enumerate(people):
            runs = times.get((person, task), [])
            if not runs:
                continue
            mean = sum(r.time_s for r in runs) / len(runs)
            done = all(r.success == "yes" for r in runs)
            x = i - 0.4 + width * (k + 0.5)
            left.bar(x, mean, width * 0.92, color=colour, edgecolor="black",
                     hatch="" if done else "//")
            left.annotate(f"{mean:.1f}" + ("" if done else "\nnot done"), (x, mean),
                          xytext=(0, 3), textcoords="offset points", ha="center",
                          va="bottom", fontsize=8)
    if any(r.success != "yes" for r in rows if r.task != "whole session"):
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="//",
                             label="not done"))
    left.set_xticks(range(len(people)), people)
    left.set_xlabel("participant")
    left.set_ylabel("time for the task (seconds)")
    left.set_title("Task times per participant", fontsize=11)
    left.margins(y=0.18)
    left.grid(True, axis="y", alpha=0.4)
    if handles:
        left.legend(handles=handles, fontsize=8, title="task", loc="upper center",
                    bbox_to_anchor=(0.5, -0.13), ncol=min(4, len(handles)))
    xs = range(len(people))
    b = [bumps[p] for p in people]
    f = [falls[p] for p in people]
    right.bar(xs, b, 0.6, color="#e07b00", edgecolor="black", label="collisions")
    right.bar(xs, f, 0.6, bottom=b, color="#d62728", edgecolor="black", hatch="xx",
              label="falls")
    for i in xs:
        right.annotate(f"{b[i]} collision{'' if b[i] == 1 else 's'}\n"
                       f"{f[i]} fall{'' if f[i] == 1 else 's'}", (i, b[i] + f[i]), xytext=(0, 3),
                       textcoords="offset points", ha="center", va="bottom", fontsize=8)
    right.set_xticks(list(xs), people)
    right.set_xlabel("participant")
    right.set_ylabel("count over all sessions")
    right.set_title("Collisions and falls", fontsize=11)
    right.set_ylim(0, max([1, *(bi + fi for bi, fi in zip(b, f, strict=True))]) * 1.3)
    counts = right.yaxis.get_major_locator()        # the default, an AutoLocator
    if isinstance(counts, MaxNLocator):
        counts.set_params(integer=True)
    right.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    right.grid(True, axis="y", alpha=0.4)
    return fig


def write_study(path: str | Path, rows: list[Row]) -> None:
    """Draw the study's task times and collisions per participant into the PNG ``path``.

    Raises:
        InputError: the file cannot be written.
    """
    save_figure(study_figure(rows), path, "study plot")
