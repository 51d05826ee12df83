"""Sensor profiles: which sensor is simulated, how it is worn, and how its returns go wrong.

A profile names the ray pattern (the paper's spinning UTM-30LX, a chest-worn depth camera, a
16-beam or a 64-beam spinning lidar), where it is mounted, and which effects of real sensors the
simulator adds. Each effect names its source; the figures are those of the datasheets and the
published characterisations cited, rounded, not fitted to any scene:

- [UTM] Hokuyo UTM-30LX datasheet (``../shared/reference/hardware.md``, ``scanner.md``):
  0.1 to 30 m, accuracy 30 mm under 10 m and 50 mm to 30 m, 0.25 degree steps, 270 degrees.
- [DEM] Demski, Mikulski, Koteras, "Characterization of Hokuyo UTM-30LX laser range finder for
  an autonomous mobile robot", 2013: returns from dark and glossy surfaces drop out or scatter,
  the error grows with the angle of incidence, beyond about 70 to 80 degrees many drop out.
- [POM] Pomerleau, Breitenmoser, Liu, Colas, Siegwart, "Noise characterization of depth sensors
  for surface inspections", 2012 (UTM-30LX among them): mixed pixels at depth edges, returns
  lying between the foreground and the background.
- [HEB] Hebert, Krotkov, "3D measurements from imaging laser radars: how good are they?", 1992:
  mixed pixels where a footprint straddles an edge.
- [KHO] Khoshelham, Elberink, "Accuracy and resolution of Kinect depth data", 2012: the depth
  error of a triangulating depth camera grows with the square of the range (a few millimetres at
  1 m, about 4 cm at 5 m).
- [RS] Intel RealSense D435 datasheet: depth field of view about 87 x 58 degrees, from about
  0.3 m, RMS error under 2 % at 2 m; glass and very dark surfaces give holes.
- [VLP] Velodyne VLP-16 datasheet: 16 beams from -15 to +15 degrees every 2 degrees, 0.2
  degrees between firings at 10 Hz, accuracy 3 cm, up to 100 m.
- [HDL] Velodyne HDL-64E S2 datasheet: 64 beams from +2 to -24.9 degrees, about 0.17 degrees
  between firings at 10 Hz, accuracy under 2 cm, up to 120 m.
- [WIN] Winter, "Human balance and posture control during standing and walking", 1995: a
  standing person sways about a degree, slowly (periods of a second or more).

The default profile ``utm30lx`` is the paper's scanner with exactly the noise model of
``scanner.md`` and no further effect, so the bundled scenes keep their figures; ``utm30lx-real``
is the same scanner with every effect switched on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from app.errors import InputError

# Surfaces that return less light: dark fabric and clothing, dark plastics ([DEM], [RS]).
DARK_LABELS = ("person", "sofa", "bag", "shoes", "cable", "bin")
# Glossy or metal surfaces that mirror the beam away ([DEM]).
SHINY_LABELS = ("pole", "lamp", "door")


@dataclass(frozen=True)
class Effects:
    """What a real sensor adds to the exact ranges; all off (zero) by default.

    Attributes:
        noise_sigma_m: range noise at zero range, one sigma (0: the scanner configuration's
            own noise model, ``scanner.md``).
        noise_per_m: growth of the sigma with range, metres per metre ([UTM], [VLP]).
        noise_per_m2: growth with the square of range, per metre ([KHO], [RS]).
        noise_cap_sigmas: no error larger than this many sigmas.
        mixed_pixel: chance that a beam beside a depth edge returns a point between the two
            surfaces ([POM], [HEB]).
        edge_jump_m: a range jump between neighbouring beams that makes a depth edge.
        dark_dropout: chance that a return from a dark surface is lost ([DEM], [RS]).
        shiny_dropout: chance that a return from a glossy or metal surface is lost ([DEM]).
        grazing_deg: incidence angle (from the surface normal) beyond which returns drop out.
        grazing_dropout: chance of losing a return at 90 degrees of incidence, growing
            linearly from ``grazing_deg`` ([DEM]).
        glass_return: chance that glass returns the beam; the rest pass it ([RS], scanner.md).
        body_radius_m: radius of the wearer's or the platform's body, a vertical cylinder under
            the sensor that the lowest rays hit (0: none).
        body_offset_m: the body's axis, sensor frame x (forward) and y, metres.
        body_top_m: the body's top below the sensor, metres (positive down).
        sway_deg: amplitude of the slow sway in pitch and roll during a sweep ([WIN]).
        sway_period_s: the sway's period, seconds.
        dropout: random drop-outs (None: the scanner configuration's own, ``scanner.md``).
    """

    noise_sigma_m: float = 0.0
    noise_per_m: float = 0.0
    noise_per_m2: float = 0.0
    noise_cap_sigmas: float = 3.0
    mixed_pixel: float = 0.0
    edge_jump_m: float = 0.3
    dark_dropout: float = 0.0
    shiny_dropout: float = 0.0
    grazing_deg: float = 75.0
    grazing_dropout: float = 0.0
    glass_return: float = 0.0
    body_radius_m: float = 0.0
    body_offset_m: tuple[float, float] = (0.0, 0.0)
    body_top_m: float = 0.2
    sway_deg: float = 0.0
    sway_period_s: float = 3.0
    dropout: float | None = None

    @property
    def own_noise(self) -> bool:
        """Whether the profile sets its own range noise (else ``scanner.md``'s)."""
        return bool(self.noise_sigma_m or self.noise_per_m or self.noise_per_m2)


@dataclass(frozen=True)
class SensorProfile:
    """A sensor, its mount and its effects.

    Attributes:
        name: the ``--profile`` name.
        description: one line, said by ``--help`` and in evaluate's tables.
        kind: ``spinning`` (the servo-spun UTM-30LX of ``scanner.md``), ``camera`` (a depth
            camera) or ``multibeam`` (a spinning multi-beam lidar).
        mount_height_m: the sensor's fixed height above the floor (None: the scene's).
        mount_pitch_deg: a camera's optical axis pitched down this much from level, known from
            the mount (the analysis gets the cloud in the level mount frame).
        h_fov_deg, v_fov_deg, columns, rows: a camera's field of view and pixels.
        elevations_deg: a multi-beam lidar's beam elevations.
        azimuth_step_deg: a multi-beam lidar's degrees between firings.
        min_range_m, max_range_m: returns outside count as none (a spinning profile uses the
            scanner configuration's).
        effects: what the simulator adds to the exact ranges.
    """

    name: str
    description: str
    kind: Literal["spinning", "camera", "multibeam"]
    mount_height_m: float | None = None
    mount_pitch_deg: float = 0.0
    h_fov_deg: float = 0.0
    v_fov_deg: float = 0.0
    columns: int = 0
    rows: int = 0
    elevations_deg: tuple[float, ...] = ()
    azimuth_step_deg: float = 0.0
    min_range_m: float = 0.1
    max_range_m: float = 30.0
    effects: Effects = field(default_factory=Effects)


# The effects of the spinning UTM-30LX worn or carried ([UTM], [DEM], [POM], [WIN]): sigma
# 1 cm growing to about 1.7 cm at 10 m and beyond (the datasheet's 30 / 50 mm are the 3-sigma
# bounds); the platform's mast and the wearer below the sensor.
_UTM_REAL = Effects(noise_sigma_m=0.008, noise_per_m=0.0008, mixed_pixel=0.5, dark_dropout=0.3,
                    shiny_dropout=0.2, grazing_dropout=0.6, glass_return=0.05,
                    body_radius_m=0.18, body_offset_m=(-0.22, 0.0), body_top_m=0.25,
                    sway_deg=0.8, sway_period_s=3.0)

PROFILES: dict[str, SensorProfile] = {p.name: p for p in (
    SensorProfile("utm30lx", "the paper's UTM-30LX spun by a servo, the scanner.md noise model "
                  "only (the default)", "spinning"),
    SensorProfile("utm30lx-real", "the UTM-30LX spun by a servo, with every effect of a real "
                  "sensor worn by a person", "spinning", effects=_UTM_REAL),
    SensorProfile("depth-camera", "a chest-worn depth camera, 87 x 58 degrees, 0.3 to 5 metres, "
                  "pitched 25 degrees down", "camera", mount_height_m=1.3,
                  mount_pitch_deg=25.0, h_fov_deg=87.0, v_fov_deg=58.0, columns=320, rows=200,
                  min_range_m=0.3, max_range_m=5.0,
                  effects=Effects(noise_sigma_m=0.001, noise_per_m2=0.0018, mixed_pixel=0.6,
                                  edge_jump_m=0.15, dark_dropout=0.35, shiny_dropout=0.3,
                                  grazing_deg=70.0, grazing_dropout=0.8, glass_return=0.02,
                                  sway_deg=0.8)),
    SensorProfile("lidar16", "a 16-beam spinning lidar on a 1.7 metre mount", "multibeam",
                  mount_height_m=1.7,
                  elevations_deg=tuple(float(-15 + 2 * k) for k in range(16)),
                  azimuth_step_deg=0.2, min_range_m=0.5, max_range_m=100.0,
                  effects=Effects(noise_sigma_m=0.01, noise_per_m=0.0002, mixed_pixel=0.5,
                                  dark_dropout=0.2, shiny_dropout=0.2, grazing_dropout=0.5,
                                  glass_return=0.05, body_radius_m=0.25,
                                  body_offset_m=(-0.15, 0.0), body_top_m=0.12, sway_deg=0.8)),
    SensorProfile("lidar64", "a 64-beam spinning lidar on a 1.7 metre mount", "multibeam",
                  mount_height_m=1.7,
                  elevations_deg=tuple(2.0 - 26.9 * k / 63 for k in range(64)),
                  azimuth_step_deg=0.17, min_range_m=0.9, max_range_m=120.0,
                  effects=Effects(noise_sigma_m=0.007, noise_per_m=0.0002, mixed_pixel=0.5,
                                  dark_dropout=0.2, shiny_dropout=0.2, grazing_dropout=0.5,
                                  glass_return=0.05, body_radius_m=0.25,
                                  body_offset_m=(-0.15, 0.0), body_top_m=0.12, sway_deg=0.8)),
)}
DEFAULT_PROFILE = "utm30lx"


def get_profile(name: str | None) -> SensorProfile:
    """The profile called ``name`` (None: the default).

    Raises:
        InputError: no such profile (one line naming the ones there are).
    """
    if name is None:
        return PROFILES[DEFAULT_PROFILE]
    if name not in PROFILES:
        raise InputError(f"--profile {name}: no such sensor profile; expected one of "
                         + ", ".join(PROFILES))
    return PROFILES[name]


def profile_names(text: str) -> list[str]:
    """Profile names from a comma-separated list (``all``: every profile), each checked."""
    names = list(PROFILES) if text == "all" else [t.strip() for t in text.split(",") if t.strip()]
    for n in names:
        get_profile(n)
    if not names:
        raise InputError(f"--profile {text!r}: expected a profile name, a comma-separated list "
                         "of them, or all")
    return names


def without_effects(profile: SensorProfile) -> SensorProfile:
    """The same sensor and mount with no effect (the ground truth's ideal sensor)."""
    return replace(profile, effects=Effects())


# ---------------------------------------------------------------------------------------------
# The ray patterns of the other sensors (sensor frame: x forward, y left, z up, the level mount)

def camera_rays(p: SensorProfile) -> np.ndarray:
    """Unit directions ``(rows, columns, 3)`` of a depth camera's pixels, pitched down by the
    mount (a pinhole over the field of view, [RS])."""
    ty = math.tan(math.radians(p.h_fov_deg / 2))
    tz = math.tan(math.radians(p.v_fov_deg / 2))
    y = np.linspace(ty, -ty, p.columns)
    z = np.linspace(tz, -tz, p.rows)
    d = np.stack(np.broadcast_arrays(np.ones((p.rows, p.columns)), y[None, :], z[:, None]),
                 axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    a = math.radians(p.mount_pitch_deg)          # positive tips the optical axis down
    rot = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    return d @ rot.T


def multibeam_rays(p: SensorProfile) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions ``(firings, beams, 3)`` of one revolution of a multi-beam lidar
    ([VLP], [HDL]) and each firing's time in seconds (10 revolutions a second)."""
    az = np.radians(np.arange(0.0, 360.0, p.azimuth_step_deg))
    el = np.radians(np.asarray(p.elevations_deg))
    d = np.stack(np.broadcast_arrays(np.cos(el)[None, :] * np.cos(az)[:, None],
                                     np.cos(el)[None, :] * np.sin(az)[:, None],
                                     np.sin(el)[None, :]), axis=-1)
    return d, np.arange(len(az)) * (0.1 / len(az))


# ---------------------------------------------------------------------------------------------
# The effects, each on whole arrays of rays (no loop over points)

def sway(directions: np.ndarray, t_s: np.ndarray, e: Effects, phase: float) -> np.ndarray:
    """Directions turned by the wearer's slow sway in pitch and roll at each ray's time
    ([WIN]); the sensor still reports them along the unswayed directions."""
    w = 2 * math.pi / e.sway_period_s
    a = math.radians(e.sway_deg)
    pitch = a * np.sin(w * t_s + phase)
    roll = a * np.sin(0.77 * w * t_s + 2.1 * phase)
    omega = np.stack(np.broadcast_arrays(roll, pitch, np.zeros_like(pitch)), axis=-1)
    out = directions + np.cross(omega, directions)       # small angles: R d = d + w x d
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def body_range(directions: np.ndarray, height_m: float, e: Effects) -> np.ndarray:
    """Range along each sensor-frame ray to the wearer's or platform's body: a vertical
    cylinder of ``body_radius_m`` round ``body_offset_m`` from ``body_top_m`` below the sensor
    to the floor (inf where the ray misses it)."""
    out = np.full(directions.shape[:-1], np.inf)
    if e.body_radius_m <= 0:
        return out
    ox, oy = -e.body_offset_m[0], -e.body_offset_m[1]      # the sensor relative to the axis
    dx, dy, dz = directions[..., 0], directions[..., 1], directions[..., 2]
    a = dx * dx + dy * dy
    b = 2 * (ox * dx + oy * dy)
    c = ox * ox + oy * oy - e.body_radius_m ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = b * b - 4 * a * c
        t_side = (-b - np.sqrt(disc)) / (2 * a)
        z = t_side * dz
        side = (disc >= 0) & (t_side > 0) & (z <= -e.body_top_m) & (z >= -height_m)
        out[side] = t_side[side]
        # the body's top: a disc at z = -body_top_m
        t_top = -e.body_top_m / dz
        px, py = ox + t_top * dx, oy + t_top * dy
        top = (dz < 0) & (px * px + py * py <= e.body_radius_m ** 2) & (t_top < out)
    out[top] = t_top[top]
    return out


def mixed_pixels(r: np.ndarray, e: Effects, rng: np.random.Generator) -> np.ndarray:
    """At a depth edge between two neighbouring beams (along the last axis), the farther beam
    returns, with chance ``mixed_pixel``, a point between the two surfaces ([POM], [HEB])."""
    if e.mixed_pixel <= 0 or r.shape[-1] < 2:
        return r
    out = r.copy()
    a, b = r[..., :-1], r[..., 1:]
    with np.errstate(invalid="ignore"):
        edge = np.isfinite(a) & np.isfinite(b) & (np.abs(a - b) > e.edge_jump_m)
    pick = edge & (rng.random(edge.shape) < e.mixed_pixel)
    near, far = np.minimum(a, b), np.maximum(a, b)
    with np.errstate(invalid="ignore"):
        mixed = near + rng.random(edge.shape) * (far - near)
    far_is_b = b > a
    idx = np.nonzero(pick)
    col = idx[-1] + far_is_b[idx].astype(np.int64)     # the farther beam of the pair
    out[(*idx[:-1], col)] = mixed[idx]
    return out


def noisy(r: np.ndarray, e: Effects, rng: np.random.Generator) -> np.ndarray:
    """Range noise whose sigma grows with range ([UTM], [KHO], [VLP]), capped."""
    sigma = e.noise_sigma_m + e.noise_per_m * np.nan_to_num(r, posinf=0.0) \
        + e.noise_per_m2 * np.nan_to_num(r, posinf=0.0) ** 2
    err = np.clip(rng.standard_normal(r.shape), -e.noise_cap_sigmas, e.noise_cap_sigmas)
    return r + err * sigma


def dropped(labels: np.ndarray, cos_incidence: np.ndarray, e: Effects, random_dropout: float,
            rng: np.random.Generator) -> np.ndarray:
    """Which returns are lost: dark and shiny surfaces, grazing incidence ([DEM], [RS]) and the
    sensor's random drop-outs."""
    p = np.full(labels.shape, random_dropout)
    if e.dark_dropout:
        p = np.maximum(p, np.isin(labels, DARK_LABELS) * e.dark_dropout)
    if e.shiny_dropout:
        p = np.maximum(p, np.isin(labels, SHINY_LABELS) * e.shiny_dropout)
    if e.grazing_dropout:
        inc = np.degrees(np.arccos(np.clip(np.abs(cos_incidence), 0.0, 1.0)))
        p = np.maximum(p, np.clip((inc - e.grazing_deg) / (90.0 - e.grazing_deg), 0, 1)
                       * e.grazing_dropout)
    return rng.random(labels.shape) < p
