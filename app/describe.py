"""The plain-text summary of a scene model that ``guidedog analyze`` prints.

Pure logic: it reads the model and returns lines; it speaks nothing and imports no UI.
"""

from __future__ import annotations

from typing import Any


def _metres(v: float) -> str:
    return f"{v:.2f} metres"


def summary_lines(model: dict[str, Any]) -> list[str]:
    """A few plain lines a person reads: the hazards first, then what the scan found."""
    lines = []
    for h in model["hazards"]:
        lines.append(f"{h['type'].replace('_', ' ').capitalize()}: {_metres(h['distance'])}, "
                     f"bearing {h['bearing_deg']:.0f} degrees, {h['severity']}.")
    if model["floor"] is None:
        lines.append("No floor found: the map is unknown.")
    else:
        f = model["floor"]
        lines.append(f"Floor ({f['kind']}): the scanner stands {_metres(model['sensor_height'])}"
                     " above it.")
        if model["ceiling"] is not None:
            lines.append(f"Ceiling: {_metres(model['ceiling']['height'])} above the floor.")
    counts = {k: len(model[k]) for k in ("hazards", "walls", "doors", "windows", "objects")}
    lines.append("Found: " + ", ".join(f"{n} {k if n != 1 else k[:-1]}"
                                      for k, n in counts.items()) + ".")
    for w in model["walls"]:
        lines.append(f"Wall {w['id']}: {_metres(w['distance'])} away, bearing "
                     f"{w['bearing_deg']:.0f} degrees, {_metres(w['length'])} long.")
    t = model["timings_ms"]
    lines.append(f"{model['stats']['input_points']:,} points, "
                 f"{model['stats']['downsampled_points']:,} after downsampling, analysed in "
                 f"{t['total']:.0f} milliseconds.")
    return lines
