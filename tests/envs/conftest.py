"""Shared fixtures: one small antipodal family and its frozen frame, calibrated once."""

from __future__ import annotations

import pytest

import fsapio
from fsapio.runs import calibrated_frame

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

#: Six drones swapping across a 60 m circle: they meet at the centre within seconds.
FAMILY = {"n": 6, "radius": 60.0, "noise": 1.0}


@pytest.fixture(scope="session")
def frame() -> fsapio.SafetyModel:
    """The family's calibrated frame (shared, so that each env skips calibration)."""
    return calibrated_frame(fsapio.Scenario.antipodal(**FAMILY))


@pytest.fixture(scope="session")
def make_env(frame):
    """``make_env(**options)``: a parallel env of the family."""
    from fsapio import envs

    def make(**options):
        return envs.parallel_env(
            "antipodal", scenario_options=FAMILY, safety_model=frame, **options
        )

    return make
