"""The analysis engine: cloud in, scene model out (pure logic: no hardware, speech or UI)."""
