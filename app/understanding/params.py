"""The detectors' thresholds: typed, frozen parameter groups with their units.

Every threshold a detector of scene understanding uses is a field of one group here, named with
its unit (``_m`` metres, ``_m2`` square metres, ``_deg`` degrees, ``_cells`` floor-map cells).
The values live in ``config/default.yaml`` under ``analysis.detectors`` (one mapping per group,
every key commented), so a ``--config`` file can change any of them and ``evaluate`` can sweep
them; :func:`detector_params` checks them (types and ranges, one line naming the key) and
returns the groups. The groups carry no defaults of their own: the configuration is the one
place the numbers live.
"""

from __future__ import annotations

from dataclasses import dataclass

from app.config import AnalysisConfig, _rng, build_section, plain


@dataclass(frozen=True)
class FloorHazardParams:
    """Steps, stairs, drop-offs, kerbs and ramps found in the floor map (``floorhazards.py``)."""

    min_step_m: float = _rng(0.005, 0.5)           # a level change under this is no step
    rise_min_m: float = _rng(0.01, 0.5)            # a stair riser at least this high ...
    rise_max_m: float = _rng(0.01, 0.5)            # ... and at most this high
    run_min_m: float = _rng(0.05, 2)               # a stair tread at least this deep ...
    run_max_m: float = _rng(0.05, 2)               # ... and at most this deep
    max_step_up_m: float = _rng(0.05, 1)           # a platform higher than this is furniture
    min_raised_area_m2: float = _rng(0, 100)       # a raised region smaller is no step
    raised_band_m: float = _rng(0.1, 3)            # returns up to this height describe it
    deep_m: float = _rng(0.05, 5)                  # this far below counts with its edge hidden
    merge_cells: int = _rng(0, 50)                 # lower cells this close are one hazard
    flat_sd_m: float = _rng(0.001, 0.5)            # a cell this tight is a level surface
    ceiling_free_m: float = _rng(0.5, 5)           # returns above do not hide a drop
    drop_range_m: float = _rng(0.5, 30)            # possible drops looked for this close
    empty_run_cells: int = _rng(1, 50)             # empty cells after an edge: a possible drop
    slope_min_deg: float = _rng(0, 45)             # ground tilted more than this is a slope
    kerb_side_m: float = _rng(0.05, 2)             # local ground measured this far each side


@dataclass(frozen=True)
class DetectorParams:
    """Every detector's parameter group, as ``analysis.detectors`` in the configuration."""

    floor_hazards: FloorHazardParams


def detector_params(cfg: AnalysisConfig) -> DetectorParams:
    """The checked parameter groups of ``cfg.detectors``.

    Raises:
        ConfigError: a missing or unknown key, a wrong type or a value out of range, in one
            line naming ``analysis.detectors.<group>.<key>``.
    """
    return build_section(DetectorParams, plain(cfg.detectors), "analysis.detectors")
