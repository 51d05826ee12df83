"""Scoring the analysis against ground truth: ``guidedog evaluate``."""
