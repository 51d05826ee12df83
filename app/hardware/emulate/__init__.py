"""Emulators of the UTM-30LX and the EX-106+ on pseudo-terminals.

:class:`~app.hardware.emulate.rig.EmulatedRig` starts both, coupled: the emulated laser sees
a :class:`~app.hardware.emulate.ranges.RangeSource` at the emulated servo's angle of each beam.
The drivers open the two slave paths exactly as they would open real devices.
"""
