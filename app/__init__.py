"""guidedog: a virtual guide dog that scans a room with a spinning laser and describes it."""

__version__ = "0.1.0"
