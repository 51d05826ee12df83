"""A sweep with a lead-in through the emulated devices: it starts before forward, and its cloud
is still in the frame whose +x is forward (the simulator's scan of the same scene)."""

from __future__ import annotations

import numpy as np
import open3d as o3d

from app.config import Config
from app.hardware.emulate.rig import EmulatedRig
from app.hardware.sweep import HardwareScanner
from app.scan.lines import assemble, azimuth_deg
from app.sim.simulator import Simulator
from app.streaming import with_lead_in
from tests.conftest import scene_path

from .conftest import with_ports


def test_a_lead_in_sweep_starts_before_forward_in_the_same_frame(config: Config) -> None:
    config = with_lead_in(config, 30.0)
    sim = Simulator.from_scene_file(scene_path("seminar_room"), config)
    rig = EmulatedRig(config.scanner, sim, time_scale=5.0).start()
    try:
        with HardwareScanner(with_ports(config, rig)) as scanner:
            lines = scanner.sweep()
    finally:
        rig.stop()
    az = azimuth_deg(lines.phi_deg[:, 0], config.scanner)
    # (a loaded machine's emulator may lose a few lines at either end: degrees, not 30)
    assert abs(az[0] + 30.0) < 5.0 and abs(az[-1] - 150.0) < 5.0
    assert np.all(np.diff(az) > -0.5)                      # forward in one turn
    live = assemble(lines, config.scanner).points
    simulated = sim.scan(seed=0).points                     # the same lead-in, simulated
    a = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(live))
    b = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(simulated))
    assert np.median(np.asarray(a.compute_point_cloud_distance(b))) < 0.02
    # and the simulator's frame did not turn: the same surfaces as without the lead-in
    plain = Simulator.from_scene_file(scene_path("seminar_room"), with_lead_in(config, 0.0))
    c = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(plain.scan(seed=0).points))
    assert np.median(np.asarray(b.compute_point_cloud_distance(c))) < 0.02
