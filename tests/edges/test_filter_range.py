"""``filter.range`` (which replaces the filter's derived partner ranges) is refused
below the braking range at the closing speeds the scenario allows, naming the bound;
at every accepted range a head-on ``cbf`` pair at full speed never closes below the
separation D_s = r_i + r_j + filter.margin (beyond the discretisation tolerance δ of
docs/method.md §4b)."""

from __future__ import annotations

import re

import pytest

import fsapio

DT, A_MAX, V_MAX = 0.05, 10.0, 15.0
ALPHA = A_MAX / 3
CLOSING = 2 * (V_MAX + A_MAX * DT)
BOUND = 2 * 1.0 + 13.0 + CLOSING**2 / (4 * ALPHA) + CLOSING * DT  # 88.625 m at the defaults
DELTA = (2 * A_MAX * DT) ** 2 / (4 * ALPHA) + 2 * A_MAX * DT**2


def head_on(range_m: float, offset: float = 0.0) -> fsapio.Scenario:
    return fsapio.Scenario(
        [[-400.0, 0.0, 60.0], [400.0, offset, 60.0]],
        [[V_MAX, 0.0, 0.0], [-V_MAX, 0.0, 0.0]],
        goals=[[400.0, 0.0, 60.0], [-400.0, offset, 60.0]],
        cruise_speed=V_MAX,
        parameters={"filter.range": range_m, "sim.duration": 60.0},
    )


@pytest.mark.parametrize("range_m", [0.5, 5.0, 20.0, 88.0])
def test_a_range_below_the_braking_range_is_refused_with_the_bound(range_m: float) -> None:
    with pytest.raises(fsapio.InvalidArgumentError) as info:
        head_on(range_m)
    message = str(info.value)
    assert message.startswith("filter.range: must be 0 (derived) or at least the braking range")
    bound = float(re.search(r"allows, ([0-9.]+) m", message).group(1))  # type: ignore[union-attr]
    assert bound == pytest.approx(BOUND, abs=1e-3)


def test_the_bound_follows_the_speed_limit() -> None:
    slow = {"sim.v_max": 5.0, "filter.range": 30.0}
    s = fsapio.Scenario.antipodal(4).with_parameters(slow)
    assert s.parameters()["filter.range"] == 30.0
    with pytest.raises(fsapio.InvalidArgumentError, match=r"^filter\.range: "):
        s.with_parameters({"sim.v_max": 15.0})


@pytest.mark.parametrize("range_m", [0.0, BOUND, 1.5 * BOUND, 400.0])
@pytest.mark.parametrize("offset", [0.0, 3.0])
def test_a_head_on_cbf_pair_never_closes_below_the_separation(
    range_m: float, offset: float
) -> None:
    result = fsapio.simulate(head_on(range_m, offset), "cbf", record=("positions",))
    d = ((result.positions[:, 0] - result.positions[:, 1]) ** 2).sum(axis=1) ** 0.5
    assert d.min() >= 15.0 - DELTA, f"range {range_m}: {d.min():.3f} m"
    assert result.metrics["collisions"] == 0
