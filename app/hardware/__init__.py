"""The real scanner: the Hokuyo UTM-30LX (SCIP 2.0) spun by a Dynamixel EX-106+ (Protocol 1.0).

* :mod:`app.hardware.scip` and :mod:`app.hardware.dxl`: the two wire protocols, pure functions.
* :mod:`app.hardware.hokuyo`: :class:`~app.hardware.hokuyo.LaserScanner` and the UTM-30LX driver.
* :mod:`app.hardware.dynamixel`: :class:`~app.hardware.dynamixel.Servo` and the EX-106+ driver.
* :mod:`app.hardware.sweep`: :class:`~app.hardware.sweep.HardwareScanner`, one 180-degree sweep
  into :class:`~app.scan.lines.ScanLines`.
* :mod:`app.hardware.emulate`: both devices emulated on pseudo-terminals.
"""
