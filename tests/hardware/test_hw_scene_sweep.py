"""The emulated rig backed by a scene: the sweep's cloud is analysed like any other, and it
agrees with the simulator's scan of the same scene within the noise."""

from __future__ import annotations

import numpy as np
import open3d as o3d

from app.config import Config
from app.hardware.emulate.rig import EmulatedRig
from app.hardware.sweep import HardwareScanner
from app.scan.lines import assemble
from app.sim.simulator import Simulator
from app.understanding import understand
from tests.conftest import scene_path

from .conftest import with_ports


def test_a_scene_swept_through_the_devices_matches_the_simulated_scan(config: Config) -> None:
    sim = Simulator.from_scene_file(scene_path("seminar_room"), config)
    rig = EmulatedRig(config.scanner, sim, time_scale=5.0).start()   # jitter scales with it
    try:
        with HardwareScanner(with_ports(config, rig)) as scanner:
            lines = scanner.sweep()
    finally:
        rig.stop()
    live = assemble(lines, config.scanner).points
    model = understand(live, config.analysis, source={"kind": "scanner", "name": "emulated"}).model
    assert model["floor"] is not None and abs(model["sensor_height"] - 0.75) < 0.02
    assert len(model["walls"]) >= 4
    simulated = sim.scan(seed=0).points
    a = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(live))
    b = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(simulated))
    gap = np.asarray(a.compute_point_cloud_distance(b))
    # every live return lies on the surfaces the simulator sees, within the range noise
    assert np.median(gap) < 0.02
    assert np.percentile(gap, 95) < 0.05
