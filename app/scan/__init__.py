"""Scan lines and their assembly into the sensor-frame cloud, shared by every source."""
