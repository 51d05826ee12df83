"""The simulated spinning scanner: the real scan pattern cast at a scene's meshes.

The servo turns at constant speed; its position is read (whole units, as the EX-106+ reports
it) once a line, and each beam's angle is interpolated from those reads at the beam's own time,
exactly as the hardware path does. The beams are cast with Open3D's ``RaycastingScene`` from the
scanner's pose (its position, height, yaw and tilt in the scene), the range noise and drop-outs
of ``scanner.md`` are added, and the lines go through the shared :func:`app.scan.lines.assemble`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import open3d as o3d

from app.config import Config, ScannerConfig
from app.scan.lines import Cloud, ScanLines, assemble, beam_rays, beam_times_ms, concat
from app.scan.lines import interpolate_phi as _interp
from app.sim import profiles as prof
from app.sim.meshes import Part, scene_parts
from app.sim.profiles import Effects, SensorProfile
from app.sim.scene import ScannerPose, Scene, load_scene

NO_HIT = "none"
BODY = "body"           # what a return from the wearer's or the platform's own body is labelled


def pose_matrix(pose: ScannerPose) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation from the sensor frame to the world for a scanner pose.

    The tilt is [pitch, roll] in degrees: pitch turns about the sensor's y axis (positive tips
    the forward axis down), roll about its x axis (positive lifts the left side).
    """
    yaw, pitch, roll = (math.radians(a) for a in (pose.yaw, *pose.tilt))
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                   [0, 0, 1]])
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0],
                   [-math.sin(pitch), 0, math.cos(pitch)]])
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)],
                   [0, math.sin(roll), math.cos(roll)]])
    return rz @ ry @ rx, np.array([pose.position[0], pose.position[1], pose.height])


def _raycaster(parts: list[Part]) -> o3d.t.geometry.RaycastingScene:
    scene = o3d.t.geometry.RaycastingScene()
    for part in parts:
        scene.add_triangles(o3d.core.Tensor(part.vertices.astype(np.float32)),
                            o3d.core.Tensor(part.triangles.astype(np.uint32)))
    return scene


class Simulator:
    """Casts a sensor's beams at one scene: by default the spinning scanner of ``scanner.md``.

    Args:
        scene: the loaded scene.
        geom: the scanner's geometry, timing, noise and calibration.
        pose: where the scanner stands (default: the scene's own scanner pose).
        profile: the sensor, its mount and its effects (``app.sim.profiles``; default: the
            paper's UTM-30LX with the ``scanner.md`` noise only).
    """

    def __init__(self, scene: Scene, geom: ScannerConfig, pose: ScannerPose | None = None,
                 profile: SensorProfile | None = None):
        self.scene = scene
        self.geom = geom
        self.profile = profile or prof.get_profile(None)
        self.pose = self._mounted(pose or scene.scanner)
        parts = scene_parts(scene)
        # opaque parts first, in the scene's order (their geometry ids), then the glass
        self.parts: list[Part] = [p for p in parts if not p.glass] + [p for p in parts if p.glass]
        self.n_opaque = sum(1 for p in parts if not p.glass)
        self._raycaster = _raycaster(self.parts[:self.n_opaque])
        self._glass = _raycaster(self.parts[self.n_opaque:]) if self.n_opaque < len(parts) \
            else None
        # part indices, then "nothing" (len(parts)), then the body (len(parts) + 1)
        self.labels = np.array([p.label for p in self.parts] + [NO_HIT, BODY])
        self.instances = np.array([p.instance for p in self.parts] + [NO_HIT, BODY])

    @classmethod
    def from_scene_file(cls, path: str | Path, config: Config,
                        profile: SensorProfile | None = None) -> Simulator:
        """A simulator for the scene file at ``path``."""
        return cls(load_scene(path), config.scanner, profile=profile)

    def with_pose(self, pose: ScannerPose) -> Simulator:
        """The same scene seen from another pose (the meshes are shared, not rebuilt)."""
        other = object.__new__(Simulator)
        other.__dict__.update(self.__dict__)
        other.pose = self._mounted(pose)
        return other

    def _mounted(self, pose: ScannerPose) -> ScannerPose:
        """The pose at the profile's fixed mount height (under the ceiling), if it has one."""
        h = self.profile.mount_height_m
        if h is None:
            return pose
        if self.scene.room is not None and self.scene.room.ceiling:
            h = min(h, self.scene.room.height - 0.1)
        return replace(pose, height=h)

    @property
    def effects(self) -> Effects:
        """The profile's effects."""
        return self.profile.effects

    # -- casting ----------------------------------------------------------------------------

    def cast(self, origins: np.ndarray, directions: np.ndarray,
             cos_incidence: np.ndarray | None = None,
             glass: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Cast sensor-frame rays; return the exact range (inf: no hit) and the part index.

        Args:
            origins: ``(..., 3)`` ray origins, sensor frame.
            directions: ``(..., 3)`` unit directions, sensor frame.
            cos_incidence: filled, when given, with the cosine between each ray and the
                normal of what it hit (the rays' shape).
            glass: the random source of the glass's few returns (None: glass passes all).

        Returns:
            ``(ranges, part)``: float64 metres and int64 indices into ``self.parts``
            (``len(self.parts)`` where nothing was hit), each of the rays' shape.
        """
        rot, trans = pose_matrix(self.pose)
        shape = origins.shape[:-1]
        rays = np.empty((*shape, 6), dtype=np.float32)
        rays[..., :3] = origins @ rot.T + trans
        rays[..., 3:] = directions @ rot.T
        hit = self._raycaster.cast_rays(o3d.core.Tensor(rays.reshape(-1, 6)))
        t = hit["t_hit"].numpy().astype(np.float64).reshape(shape)
        ids = hit["geometry_ids"].numpy().astype(np.int64).reshape(shape)
        ids[ids >= self.n_opaque] = len(self.parts)
        if cos_incidence is not None:
            normals = hit["primitive_normals"].numpy().astype(np.float64).reshape(*shape, 3)
            cos_incidence[...] = np.einsum("...k,...k->...", normals, rays[..., 3:])
        if glass is not None and self._glass is not None and self.effects.glass_return > 0:
            # glass passes most beams ([RS], scanner.md): a few return from the pane
            g = self._glass.cast_rays(o3d.core.Tensor(rays.reshape(-1, 6)))
            tg = g["t_hit"].numpy().astype(np.float64).reshape(shape)
            back = (tg < t) & (glass.random(shape) < self.effects.glass_return)
            t[back] = tg[back]
            ids[back] = self.n_opaque + g["geometry_ids"].numpy().astype(np.int64).reshape(
                shape)[back]
            if cos_incidence is not None:
                cos_incidence[back] = 1.0
        if self.scene.room is None:
            # outdoors the ground is a disc of radius ``ground`` around the scanner's place
            with np.errstate(invalid="ignore"):
                at = rays[..., :2] + rays[..., 3:5] * t[..., None]
            far = np.hypot(at[..., 0] - self.scene.scanner.position[0],
                           at[..., 1] - self.scene.scanner.position[1]) > self.scene.ground
            gone = far & np.isfinite(t)
            t[gone] = np.inf
            ids[gone] = len(self.parts)
        return t, ids

    def line_ranges(self, phi_deg: np.ndarray) -> np.ndarray:
        """Exact ranges of one line whose beams have the servo angles ``phi_deg`` (B,).

        This is the range source of the emulated laser: ``phi_deg`` are calibrated angles (the
        sensor frame's azimuth of the scan plane), no noise (the emulator adds its own),
        ``inf`` where nothing is hit.
        """
        g = self.geom
        raw = (np.asarray(phi_deg, dtype=np.float64) - g.servo_zero_deg) * g.phi_sign
        origins, directions = beam_rays(raw[None, :], g)
        t, _ = self.cast(origins[0], directions[0])
        return t

    # -- the sweep --------------------------------------------------------------------------

    def line_count(self) -> int:
        """Lines in one sweep at the configured speed."""
        return max(2, int(round(self.geom.sweep_time_s * 1000.0 / self.geom.line_period_ms)))

    def servo_reads(self) -> tuple[np.ndarray, np.ndarray]:
        """Timed servo position reads over the sweep: one a line, whole position units."""
        g = self.geom
        n = self.line_count()
        t = np.arange(n + 1) * g.line_period_ms
        exact = self.true_phi(t)
        position = np.round(exact / g.servo_deg_per_unit) + g.servo_start_position
        return t, position

    def true_phi(self, t_ms: np.ndarray) -> np.ndarray:
        """The servo's true angle at time ``t_ms`` (constant speed over the sweep), degrees from
        forward: the sweep starts ``lead_in_deg`` before it."""
        g = self.geom
        return np.clip(np.asarray(t_ms) / (g.sweep_time_s * 1000.0), 0.0, 1.0) * g.sweep_deg \
            - g.lead_in_deg

    def lines(self, seed: int = 0, block: int = 20, noise: bool = True) -> Iterator[ScanLines]:
        """The sweep as a stream of blocks of lines, in sweep order.

        Args:
            seed: seed of the range noise and the drop-outs (and the profile's effects).
            block: lines a block.
            noise: False for the exact ranges (ground truth), no drop-outs, no effects.
        """
        g = self.geom
        rng = np.random.default_rng(seed)
        read_t, read_pos = self.servo_reads()
        n = self.line_count()
        real = noise and self.effects != Effects()
        for start in range(0, n, block):
            stamps = np.arange(start, min(n, start + block)) * g.line_period_ms
            beam_t = beam_times_ms(stamps, g)
            true = self.true_phi(beam_t)
            origins, directions = beam_rays(true, g)
            if real:
                r, part = self._real(origins, directions, beam_t / 1000.0, rng)
            else:
                r, part = self.cast(origins, directions)
                if noise:
                    r = self._noisy(r, rng)
            r[r >= g.max_range_m] = np.nan
            r[~np.isfinite(r)] = np.nan
            phi = _interp(beam_t, read_t, read_pos, g)
            yield ScanLines(stamp_ms=stamps, ranges_m=r.astype(np.float32), phi_deg=phi,
                            labels=self.labels[part])

    def _real(self, origins: np.ndarray, directions: np.ndarray, t_s: np.ndarray,
              rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Ranges and part indices of rays with the profile's effects, in the order a real
        sensor makes them: the sway moves the rays, the body and glass intercept them, the
        edges mix, the noise is added and the lost returns dropped (NaN)."""
        e = self.effects
        cast_dirs = directions
        if e.sway_deg:
            cast_dirs = prof.sway(directions, t_s, e, phase=float(rng.uniform(0, 2 * np.pi)))
        cos_inc = np.ones(directions.shape[:-1])
        r, part = self.cast(origins, cast_dirs, cos_incidence=cos_inc, glass=rng)
        body = prof.body_range(cast_dirs, self.pose.height, e)
        on_body = body < r
        r[on_body] = body[on_body]
        part[on_body] = len(self.parts) + 1
        r = prof.mixed_pixels(r, e, rng)
        if e.own_noise:
            r = prof.noisy(r, e, rng)
            random_dropout = self.geom.dropout if e.dropout is None else e.dropout
        else:
            r = self._noisy(r, rng)
            random_dropout = 0.0 if e.dropout is None else e.dropout  # _noisy drops its own
        lost = prof.dropped(self.labels[part], cos_inc, e, random_dropout, rng)
        r[lost] = np.nan
        return r, part

    def _pattern(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A camera's or a multi-beam lidar's rays: origins, directions ``(L, B, 3)`` and
        each ray's time in seconds ``(L, B)``."""
        p = self.profile
        if p.kind == "camera":
            d = prof.camera_rays(p)
            t = np.zeros(d.shape[:-1])
        else:
            d, t_line = prof.multibeam_rays(p)
            t = np.broadcast_to(t_line[:, None], d.shape[:-1])
        return np.zeros_like(d), d, t

    def _pattern_cloud(self, seed: int, noise: bool) -> Cloud:
        """A camera's frame or a multi-beam lidar's revolution as a sensor-frame cloud."""
        p = self.profile
        origins, directions, t_s = self._pattern()
        if noise:
            r, part = self._real(origins, directions, t_s, np.random.default_rng(seed))
        else:
            r, part = self.cast(origins, directions)
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(r) & (r >= p.min_range_m) & (r <= p.max_range_m)
        pts = origins[ok] + directions[ok] * r[ok, None]
        line = np.broadcast_to(np.arange(r.shape[0])[:, None], r.shape)[ok]
        return Cloud(points=pts, labels=self.labels[part[ok]], line=line)

    def _noisy(self, r: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        g = self.geom
        far = r > g.far_range_m
        sigma = np.where(far, g.noise_sigma_far_m, g.noise_sigma_m)
        cap = np.where(far, g.noise_max_far_m, g.noise_max_m)
        e = np.clip(rng.standard_normal(r.shape) * sigma, -cap, cap)
        out = r + e
        out[rng.random(r.shape) < g.dropout] = np.nan
        return out

    def ideal_hits(self) -> tuple[np.ndarray, np.ndarray]:
        """Every beam of the sweep cast exactly (no noise, no drop-outs): world-frame hit points
        ``(N, 3)`` and the index of the part each hit, for the ground truth (the profile's own
        ray pattern, range and mount: what this sensor could see at all)."""
        g = self.geom
        if self.profile.kind != "spinning":
            origins, directions, _ = self._pattern()
            r, part = self.cast(origins, directions)
            p = self.profile
            with np.errstate(invalid="ignore"):
                ok = np.isfinite(r) & (r >= p.min_range_m) & (r <= p.max_range_m)
            rot, trans = pose_matrix(self.pose)
            return (origins[ok] + directions[ok] * r[ok, None]) @ rot.T + trans, part[ok]
        stamps = np.arange(self.line_count()) * g.line_period_ms
        origins, directions = beam_rays(self.true_phi(beam_times_ms(stamps, g)), g)
        r, part = self.cast(origins, directions)
        ok = np.isfinite(r) & (r >= g.min_range_m) & (r < g.max_range_m)
        rot, trans = pose_matrix(self.pose)
        pts = (origins[ok] + directions[ok] * r[ok, None]) @ rot.T + trans
        return pts, part[ok]

    def scan_lines(self, seed: int = 0, noise: bool = True) -> ScanLines:
        """The whole sweep's lines (the spinning scanner's profiles only)."""
        if self.profile.kind != "spinning":
            raise ValueError(f"profile {self.profile.name} has no scan lines")
        return concat(list(self.lines(seed=seed, noise=noise)))

    def scan(self, seed: int = 0, noise: bool = True) -> Cloud:
        """One whole sweep (a camera's frame, a lidar's revolution), as the sensor-frame cloud
        with a label per point."""
        if self.profile.kind != "spinning":
            return self._pattern_cloud(seed, noise)
        return assemble(self.scan_lines(seed=seed, noise=noise), self.geom)
