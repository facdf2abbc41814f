"""Shared pytest configuration: the Hypothesis profiles.

Select a profile with ``HYPOTHESIS_PROFILE=thorough``; the default is ``ci``, which
draws the same examples on every run (``derandomize``: CI passes or fails on the code,
not on the draw); ``thorough`` draws new ones each time, to look for new failures.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=50,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough", max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
