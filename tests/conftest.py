"""Shared test configuration: headless plots, reproducible hypothesis settings."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import settings  # noqa: E402

settings.register_profile("hexopt", deadline=None, max_examples=50, derandomize=True)
settings.load_profile("hexopt")
