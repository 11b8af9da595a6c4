"""Shared test configuration: headless matplotlib, hypothesis profiles."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# every `partfeeder fences` call checks its design in pymunk (24 traversals by
# default); CLI tests run it twice, the physics tests choose their own counts
os.environ.setdefault("PARTFEEDER_FENCE_PHYSICS_TRIALS", "2")

from hypothesis import settings  # noqa: E402

settings.register_profile("ci", max_examples=50, deadline=None)
settings.load_profile("ci")

