"""Walking in a simulated scene: the user's pose, steps, turns, collisions and falls.

The user carries the scanner; a step moves the scanner's pose in the scene, and the scene is
then rescanned from there. Before a step, horizontal rays are cast from the user's body in the
walking direction at a few heights (ankle to head) and a body's width apart, and vertical rays
down from head height over the ground the body sweeps (a table top or a shelf the horizontal
rays pass under or over): anything nearer than the step plus the body radius is a collision
at its height and the step does not happen. A step whose
new floor is more than :data:`FALL_DROP_M` lower (or that enters a stairs-down or drop-off
region) is a fall: it is reported and the user stays where they were, so a trial can go on.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.scan.lines import Cloud
from app.sim.meshes import surface_height
from app.sim.scene import FloorFeature
from app.sim.simulator import Simulator, pose_matrix

RAY_HEIGHTS_M = (0.1, 0.5, 1.0, 1.6)
"""Heights above the user's floor of the collision rays: ankle, knee, hip, head."""
HEAD_M = 1.8
"""The top of the walking body: vertical rays start this high above the user's floor."""
LOW_HIT_M = 0.05
"""A vertical ray's hit lower than this above the floor (a cable) is not a collision."""
SWEEP_STEP_M = 0.05
"""Spacing of the vertical rays over the swept ground."""
GROUND_LABELS = ("floor", "ceiling", "stairs", "step", "ramp", "drop_off", "cable")
FALL_DROP_M = 0.1
"""A floor this much lower under the next step is a fall."""
FALL_REGIONS = ("stairs_down", "drop_off")
IGNORED_LABELS = ("floor", "ceiling")


@dataclass(frozen=True)
class StepResult:
    """What one step or turn did.

    Attributes:
        kind: ``moved``, ``turned``, ``bump`` (something in the way; not moved), ``fall``
            (the floor drops away; not moved) or ``refused`` (the console did not take the
            step: the floor ahead was not seen).
        what: for a bump, the label of what was hit (``chair``, ``wall`` ...); for a fall,
            the floor feature (``stairs``, ``drop_off``, ``step``).
        position: the user's position in the scene after it, metres.
        heading: the user's heading after it, degrees (counter-clockwise from the scene's x).
        distance: for a bump, how far away the thing was, metres.
        height: for a bump into something the body walks into at one height (a table top,
            a shelf), how high above the floor, metres; else None.
    """

    kind: Literal["moved", "turned", "bump", "fall", "refused"]
    what: str
    position: tuple[float, float]
    heading: float
    distance: float | None = None
    height: float | None = None


class Walker:
    """The walking user in a simulated scene.

    Args:
        sim: the scene's simulator (its pose is where the user starts).
        body_radius_m: the user's body radius for collisions.
    """

    def __init__(self, sim: Simulator, body_radius_m: float = 0.25) -> None:
        self._base = sim
        self.body_radius_m = body_radius_m
        start = sim.pose
        self._floor0 = self.floor_height(start.position)
        self._scanner_height = start.height - self._floor0
        self.pose = start
        self.sim = sim

    # -- state -------------------------------------------------------------------------

    @property
    def position(self) -> tuple[float, float]:
        """The user's position in the scene, metres."""
        return (float(self.pose.position[0]), float(self.pose.position[1]))

    @property
    def heading(self) -> float:
        """The user's heading, degrees counter-clockwise from the scene's x axis."""
        return float(self.pose.yaw)

    def _set_pose(self, position: tuple[float, float], heading: float) -> None:
        height = self._scanner_height + self.floor_height(position)
        self.pose = dataclasses.replace(self.pose, position=position, yaw=heading,
                                        height=height)
        self.sim = self._base.with_pose(self.pose)

    def place(self, position: tuple[float, float], heading: float) -> None:
        """Put the user at ``position`` facing ``heading`` (a trial's or a test's start)."""
        self._set_pose((float(position[0]), float(position[1])), float(heading))

    def to_world(self, point: tuple[float, float] | list[float]) -> tuple[float, float]:
        """A user-frame floor point (x ahead, y left) as scene coordinates."""
        h = math.radians(self.heading)
        x, y = float(point[0]), float(point[1])
        px, py = self.position
        return (px + x * math.cos(h) - y * math.sin(h), py + x * math.sin(h) + y * math.cos(h))

    # -- floor -------------------------------------------------------------------------

    def _feature_at(self, position: tuple[float, float]) -> FloorFeature | None:
        index = int(self.features_at(np.array([position], dtype=np.float64))[0])
        return None if index < 0 else self._base.scene.floor[index]

    def features_at(self, xy: np.ndarray) -> np.ndarray:
        """The index in the scene's floor features of the feature under each ``(N, 2)``
        scene point, -1 on the main floor (a later feature lies on top of an earlier one)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        found = np.full(len(xy), -1, dtype=np.int64)
        for k, f in enumerate(self._base.scene.floor):
            if f.region is None:
                continue
            x0, y0, x1, y1 = f.region
            inside = ((xy[:, 0] >= min(x0, x1)) & (xy[:, 0] <= max(x0, x1))
                      & (xy[:, 1] >= min(y0, y1)) & (xy[:, 1] <= max(y0, y1)))
            found[inside] = k
        return found

    def floor_heights(self, xy: np.ndarray) -> np.ndarray:
        """Height of the floor surface under each ``(N, 2)`` scene point, metres."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        index = self.features_at(xy)
        out = np.zeros(len(xy))
        for k in np.unique(index[index >= 0]).tolist():
            sel = index == k
            out[sel] = surface_height(self._base.scene.floor[k], xy[sel, 0], xy[sel, 1])
        return out

    def floor_height(self, position: tuple[float, float]) -> float:
        """Height of the floor surface under ``position``, metres (0 on the main floor)."""
        return float(self.floor_heights(np.array([position], dtype=np.float64))[0])

    # -- moving ------------------------------------------------------------------------

    def cast(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, list[str]]:
        """Rays in scene coordinates against the scene: each one's range (inf: no hit) and
        the label of the part it hit ("" for none)."""
        rot, trans = pose_matrix(self.pose)
        ranges, part = self.sim.cast((np.asarray(origins, dtype=np.float64) - trans) @ rot,
                                     np.asarray(directions, dtype=np.float64) @ rot)
        labels = [self.sim.parts[i].label if i < len(self.sim.parts) else ""
                  for i in part.tolist()]
        return ranges, labels

    def obstacle(self, distance: float, forward: bool = True) -> tuple[str, float] | None:
        """The nearest thing the body would hit walking ``distance`` metres, or None.

        Returns:
            ``(label, metres)`` of the nearest hit closer than ``distance`` plus the body
            radius, floor and ceiling excluded.
        """
        h = math.radians(self.heading + (0.0 if forward else 180.0))
        d = np.array([math.cos(h), math.sin(h), 0.0])
        side = np.array([-d[1], d[0], 0.0])
        px, py = self.position
        floor = self.floor_height(self.position)
        r = self.body_radius_m
        origins = np.array([[px, py, floor + z] + s * side for z in RAY_HEIGHTS_M
                            for s in (-r, 0.0, r)])
        directions = np.repeat(d[None, :], len(origins), axis=0)
        ranges, labels = self.cast(origins, directions)
        best: tuple[str, float] | None = None
        for rng, label in zip(ranges.tolist(), labels, strict=True):
            if not math.isfinite(rng) or not label:
                continue
            if label in IGNORED_LABELS or rng > distance + r:
                continue
            if best is None or rng < best[1]:
                best = (label, rng)
        return best

    def overhead(self, distance: float, forward: bool = True) -> tuple[str, float, float] | None:
        """The nearest thing the body would walk into over the ground it sweeps, or None.

        Vertical rays are cast down from :data:`HEAD_M` above the floor over the rectangle
        the body sweeps walking ``distance`` metres (its width, from its centre to its front);
        a hit above :data:`LOW_HIT_M` that is not the ground is in the way. Only the ground
        the body newly enters counts: where it stands it stands already. A thing the body
        overlaps where it stands (the user placed where the scanner was, at a table's edge)
        stops only a step that leads into it, not one that leads away from it.

        Returns:
            ``(label, metres ahead, height above the floor)`` of the nearest one.
        """
        h = math.radians(self.heading + (0.0 if forward else 180.0))
        d = np.array([math.cos(h), math.sin(h)])
        side = np.array([-d[1], d[0]])
        r = self.body_radius_m
        along = np.arange(-r, distance + r + 1e-9, SWEEP_STEP_M)
        across = np.linspace(-r, r, 7)
        a, c = (v.ravel() for v in np.meshgrid(along, across))
        under = np.hypot(a, c) <= r       # under the body now
        keep = under | (a >= 0.0)
        a, c, under = a[keep], c[keep], under[keep]
        px, py = self.position
        xy = np.array([px, py]) + a[:, None] * d + c[:, None] * side
        floor = self.floor_height(self.position)
        origins = np.column_stack([xy, np.full(len(xy), floor + HEAD_M)])
        directions = np.tile([0.0, 0.0, -1.0], (len(origins), 1))
        rot, trans = pose_matrix(self.pose)
        ranges, part = self.sim.cast((origins - trans) @ rot, directions @ rot)
        height = HEAD_M - ranges
        labels = [self.sim.parts[i].label if i < len(self.sim.parts) else ""
                  for i in part.tolist()]
        solid = np.isfinite(ranges) & (height >= LOW_HIT_M) & np.array(
            [bool(lab) and lab not in GROUND_LABELS for lab in labels], dtype=bool)
        # what the body overlaps now, part by part: left behind when the step leads away
        away = {int(i) for i in np.unique(part[solid & under])
                if float(np.mean(a[solid & under & (part == i)])) < 0.0}
        best: tuple[str, float, float] | None = None
        for k in np.nonzero(solid & ~under)[0].tolist():
            if int(part[k]) in away:
                continue
            ahead = float(a[k])
            if best is None or ahead < best[1]:
                best = (labels[k], ahead, float(height[k]))
        return best

    def step(self, distance: float) -> StepResult:
        """Walk ``distance`` metres along the heading (negative: backwards).

        Returns:
            ``moved``, or ``bump`` / ``fall`` with the user left where they were.
        """
        forward = distance >= 0
        hit = self.obstacle(abs(distance), forward)
        above = self.overhead(abs(distance), forward)
        if above is not None and (hit is None or above[1] < hit[1] - 0.1):
            return StepResult("bump", above[0], self.position, self.heading, above[1],
                              above[2])
        if hit is not None:
            return StepResult("bump", hit[0], self.position, self.heading, hit[1])
        h = math.radians(self.heading)
        px, py = self.position
        target = (px + distance * math.cos(h), py + distance * math.sin(h))
        fall = self._fall(target)
        if fall is not None:
            return StepResult("fall", fall, self.position, self.heading)
        self._set_pose(target, self.heading)
        return StepResult("moved", "", self.position, self.heading)

    def _fall(self, target: tuple[float, float]) -> str | None:
        here, there = self._feature_at(self.position), self._feature_at(target)
        drop = self.floor_height(self.position) - self.floor_height(target)
        entering = there is not None and there is not here and there.type in FALL_REGIONS
        if entering or (drop > FALL_DROP_M and (there is None or there.type != "ramp")):
            kind = there.type if there is not None else (here.type if here else "step")
            return {"stairs_down": "stairs"}.get(kind, kind)
        return None

    def turn(self, degrees: float) -> StepResult:
        """Turn on the spot, ``degrees`` counter-clockwise (to the left)."""
        heading = (self.heading + degrees + 180.0) % 360.0 - 180.0
        self._set_pose(self.position, heading)
        return StepResult("turned", "", self.position, self.heading)

    def scan(self, seed: int = 0) -> Cloud:
        """The simulated scan from where the user stands now."""
        return self.sim.scan(seed=seed)
