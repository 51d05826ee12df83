"""The plain-text summary of a scene model that ``guidedog analyze`` prints.

Pure logic: it reads the model and returns lines phrased from the message catalogues (the
hazards first, as they would be spoken); it speaks nothing and imports no UI.
"""

from __future__ import annotations

from typing import Any

from app.phrasing import Phraser


def summary_lines(model: dict[str, Any], phraser: Phraser) -> list[str]:
    """A few plain lines a person reads: the hazards first, then what the scan found."""
    lines = [phraser.details(h) for h in model["hazards"]]
    lines.append(phraser.model_summary(model))
    floor = model["floor"]
    if floor is not None:
        kind = phraser.message(f"analyze.kind.{floor['kind']}")
        lines.append(phraser.message("analyze.floor", kind=kind,
                                     distance=phraser.size(model["sensor_height"])))
        if model["ceiling"] is not None:
            lines.append(phraser.message(
                "analyze.ceiling", distance=phraser.size(model["ceiling"]["height"])))
    for kind in ("doors", "windows", "walls", "objects"):
        lines += [phraser.details(item) for item in model[kind]]
    stats = model["stats"]
    lines.append(phraser.message("analyze.timing", points=f"{stats['input_points']:,}",
                                 downsampled=f"{stats['downsampled_points']:,}",
                                 ms=f"{model['timings_ms']['total']:.0f}"))
    return lines
