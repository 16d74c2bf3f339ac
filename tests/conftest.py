"""Shared test configuration: headless plots and rendering, reproducible hypothesis settings."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")  # before any test module imports mujoco

from hypothesis import settings  # noqa: E402

settings.register_profile("hexopt", deadline=None, max_examples=50, derandomize=True)
settings.load_profile("hexopt")
