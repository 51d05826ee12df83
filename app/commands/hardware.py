"""``guidedog emulate``, ``guidedog scan`` and ``guidedog devices``."""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import stat
import sys
import threading
from typing import Any

from app.config import Config
from app.errors import DeviceError, InputError
from app.hardware.emulate.faults import FAULTS, parse_faults
from app.outputs import Outputs, input_files

USB_IDS = {
    "15d1:0000": "Hokuyo URG-series laser (UTM-30LX)",
    "0403:6001": "FTDI USB-serial (USB2Dynamixel, U2D2)",
    "0403:6014": "FTDI USB-serial (U2D2)",
}


def _err(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def register(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Add ``emulate``, ``scan`` and ``devices``."""
    p = subparsers.add_parser(
        "emulate", parents=[common], help="emulate the laser and the servo on pseudo-terminals",
        description="Start an emulated UTM-30LX and EX-106+ on two pseudo-terminals, print "
                    "their paths (laser, then servo, one per line) and serve until interrupted.")
    p.add_argument("--scene", metavar="S",
                   help="the scene the laser sees: a NAME or a file (default: a box room)")
    p.add_argument("--faults", metavar="LIST", default="",
                   help="comma-separated faults to inject mid-sweep: " + ", ".join(FAULTS))
    p.add_argument("--fault-after", metavar="SECONDS", type=float, default=2.0,
                   help="emulated seconds after the laser starts streaming when faults strike")
    p.add_argument("--time-scale", metavar="X", type=float, default=1.0,
                   help="emulated time runs X times faster (scan period 25/X ms)")
    p.set_defaults(func=run_emulate)

    p = subparsers.add_parser(
        "scan", parents=[common], help="sweep the real scanner once and write the cloud",
        description="Turn the servo 180 degrees while the laser streams, assemble the "
                    "sensor-frame cloud and write it (.ply .pcd .xyz .npy). A device that does not "
                    "answer: exit status 3 and no file.")
    p.add_argument("--laser", metavar="PORT", help="laser port (default: sources.laser_port)")
    p.add_argument("--servo", metavar="PORT", help="servo port (default: sources.servo_port)")
    p.add_argument("--out", metavar="CLOUD", required=True, help="cloud file to write")
    p.set_defaults(func=run_scan)

    p = subparsers.add_parser(
        "devices", parents=[common], help="list serial devices and what answers where",
        description="List serial devices with their USB ids and probe each: SCIP VV (a "
                    "Hokuyo laser), then a Dynamixel ping (the servo).")
    p.add_argument("--port", metavar="PORT", action="append", default=[],
                   help="also probe this port (a pseudo-terminal, for example); repeatable")
    p.add_argument("--probe-timeout", metavar="SECONDS", type=float, default=0.3,
                   help="how long each probe waits for an answer (more than 0, at most 10)")
    p.add_argument("--safe", action="store_true",
                   help="switch the servo's torque off (after a scan was killed) on "
                        "sources.servo_port, --servo PORT or each --port, and say where it "
                        "answered")
    p.add_argument("--servo", metavar="PORT", default=None,
                   help="with --safe: the servo's port (default: sources.servo_port)")
    p.set_defaults(func=run_devices)


def check_seconds(flag: str, value: float, *, low: float = 0.0, high: float = 10.0,
                  low_ok: bool = False) -> float:
    """A flag's seconds: finite, more than ``low`` (or equal with ``low_ok``), at most
    ``high``.

    Raises:
        InputError: NaN, infinite or out of range.
    """
    above = value >= low if low_ok else value > low
    if not (math.isfinite(value) and above and value <= high):
        least = "at least" if low_ok else "more than"
        raise InputError(f"{flag} {value}: expected seconds, {least} {low:g} and at most "
                         f"{high:g}")
    return value


# --- emulate -------------------------------------------------------------------------------

def _range_source(config: Config, scene: str | None, seed: int) -> Any:
    from app.hardware.emulate.ranges import BoxRoom

    if not scene:
        return BoxRoom(config.scanner)
    from app.sim.simulator import Simulator
    from app.sources import resolve_path

    return Simulator.from_scene_file(resolve_path(scene), config)


def run_emulate(config: Config, args: argparse.Namespace) -> int:
    """Serve both emulated devices until interrupted."""
    from app.hardware.emulate.rig import EmulatedRig

    try:
        faults = parse_faults(args.faults)
    except ValueError as exc:
        raise InputError(f"emulate --faults: {exc}") from None
    if not (math.isfinite(args.time_scale) and 0 < args.time_scale <= 1000):
        raise InputError(f"emulate --time-scale {args.time_scale}: expected a factor more "
                         "than 0 and at most 1000")
    check_seconds("emulate --fault-after", args.fault_after, high=3600.0, low_ok=True)
    source = _range_source(config, args.scene, config.analysis.seed)
    rig = EmulatedRig(config.scanner, source, faults, args.time_scale, args.fault_after,
                      config.sources.servo_id, seed=config.analysis.seed)
    rig.start()
    try:
        print(rig.laser_path, flush=True)
        print(rig.servo_path, flush=True)
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        rig.stop()
    return 0


# --- scan ----------------------------------------------------------------------------------

def run_scan(config: Config, args: argparse.Namespace) -> int:
    """One sweep into a cloud file; nothing is written unless the sweep completed."""
    from app.cloud_io import check_cloud_path, write_cloud
    from app.hardware.sweep import HardwareScanner
    from app.scan.lines import assemble

    out = check_cloud_path(args.out)
    Outputs({"--out": out}, inputs=input_files(args))    # never the config; checked first
    for flag, port in (("--laser", args.laser), ("--servo", args.servo)):
        if port and os.path.exists(port) and not stat.S_ISCHR(os.stat(port).st_mode):
            raise InputError(f"{flag} {port}: not a serial port (a file or a folder); "
                             "expected a device such as /dev/ttyACM0 (see guidedog devices)")
    sources = dataclasses.replace(config.sources,
                                  laser_port=args.laser or config.sources.laser_port,
                                  servo_port=args.servo or config.sources.servo_port)
    config = dataclasses.replace(config, sources=sources)
    quiet = config.quiet

    def progress(fraction: float) -> None:
        if not quiet:
            _err(f"scan: {round(fraction * 100)} percent swept")

    scanner = HardwareScanner(config)
    try:
        lines = scanner.sweep(progress)
    finally:
        scanner.close()
    cloud = assemble(lines, config.scanner)
    if len(cloud) == 0:
        raise DeviceError("scan: the laser returned nothing usable; no cloud written")
    write_cloud(out, cloud.points)
    if not quiet:
        _err(f"scan: {len(lines)} lines, {len(cloud)} points written to {out}")
    return 0


# --- devices -------------------------------------------------------------------------------

def _probe(port: str, config: Config, timeout_s: float) -> str:
    from app.hardware.dynamixel import Ex106
    from app.hardware.hokuyo import Utm30lx

    laser = Utm30lx(port, config.sources.laser_baudrate, timeout_s)
    try:
        laser.open()
        prod = laser.version.get("PROD", "?")
        serial_no = laser.version.get("SERI", "?")
        return f"SCIP 2.0 laser: {prod} (serial {serial_no})"
    except DeviceError:
        pass
    finally:
        laser.close()
    servo = Ex106(port, config.sources.servo_baudrate, config.sources.servo_id, timeout_s,
                  packet_timeout_ms=min(100.0, timeout_s * 1000.0))
    try:
        servo.open()
        name = "EX-106+" if servo.model == 107 else f"model {servo.model}"
        return f"Dynamixel servo id {config.sources.servo_id}: {name}"
    except DeviceError as exc:
        if "model" in str(exc):
            return f"Dynamixel servo id {config.sources.servo_id}: {exc}"
        return "no answer (neither SCIP nor Dynamixel)"
    finally:
        servo.close()


def run_devices(config: Config, args: argparse.Namespace) -> int:
    """List serial ports (USB ids) and what answers on each; or, with ``--safe``, switch
    the servo's torque off."""
    from serial.tools import list_ports

    check_seconds("devices --probe-timeout", args.probe_timeout)
    if args.safe:
        return _safe(config, args)
    if args.servo:
        raise InputError("devices: --servo goes with --safe")

    rows: list[tuple[str, str]] = []
    for info in sorted(list_ports.comports(), key=lambda i: i.device):
        usb = ""
        if info.vid is not None and info.pid is not None:
            vidpid = f"{info.vid:04x}:{info.pid:04x}"
            usb = f" [{vidpid}{' ' + USB_IDS[vidpid] if vidpid in USB_IDS else ''}]"
        desc = info.description if info.description and info.description != "n/a" else ""
        rows.append((info.device, f"{desc}{usb}".strip()))
    known = {r[0] for r in rows}
    rows += [(p, "given with --port") for p in args.port if p not in known]
    if not rows:
        _err("devices: no serial devices found")
        return 0
    for device, desc in rows:
        answer = _probe(device, config, args.probe_timeout)
        print(f"{device}\t{desc or '-'}\t{answer}", flush=True)
    return 0


def _safe(config: Config, args: argparse.Namespace) -> int:
    """Torque off on every servo port given (or the configured one); exit 3 if none answers.

    Opening the servo switches its torque off (:meth:`~app.hardware.dynamixel.Ex106.open`),
    and closing it does again; the servo then turns freely by hand.
    """
    from app.hardware.dynamixel import Ex106

    ports = [args.servo] if args.servo else list(args.port) or [config.sources.servo_port]
    ports = [p for p in ports if p]
    if not ports:
        raise InputError("devices --safe: no servo port; expected --servo PORT, --port PORT "
                         "or sources.servo_port in the configuration")
    done = 0
    for port in ports:
        servo = Ex106(port, config.sources.servo_baudrate, config.sources.servo_id,
                      args.probe_timeout, packet_timeout_ms=min(100.0, args.probe_timeout * 1000))
        try:
            servo.open()
        except DeviceError as exc:
            _err(f"devices --safe: {port}: {exc}")
            continue
        finally:
            servo.close()
        if servo.torque_off_confirmed:
            done += 1
            print(f"{port}\tservo id {config.sources.servo_id}: torque off", flush=True)
    if not done:
        raise DeviceError("devices --safe: no servo answered; its torque may still be on "
                          "(switch its power off)")
    return 0
