"""One start-geometry check for every entry: no two bodies may start overlapping,
|x_i − x_j| < r_i + r_j (the scenario file's rule), whether the scenario comes from
arrays, formations, a builder, a parameter change, a sweep or a file — and what
``to_toml`` writes, ``load`` reads back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsapio

OVERLAP = r"closer than their body radii"


def two(gap: float, **options: object) -> fsapio.Scenario:
    positions = [[0.0, 0.0, 60.0], [gap, 0.0, 60.0]]
    goals = [[500.0, 0.0, 60.0], [500.0 + gap, 0.0, 60.0]]
    return fsapio.Scenario(positions, goals=goals, **options)  # type: ignore[arg-type]


def test_arrays_with_touching_bodies_are_refused_and_apart_accepted() -> None:
    assert len(two(2.0).positions) == 2  # r_0 + r_1 = 2 m exactly: touching is allowed
    with pytest.raises(
        fsapio.InvalidArgumentError,
        match=rf"^positions: drone 1 starts 1.5 m from drone 0, {OVERLAP} r_0 \+ r_1 \(2 m\)",
    ):
        two(1.5)
    with pytest.raises(fsapio.InvalidArgumentError, match=OVERLAP):
        two(8.0, radii=[5.0, 4.0])
    with pytest.raises(fsapio.InvalidArgumentError, match=OVERLAP):
        two(8.0, parameters={"metrics.body_radius": 4.5})


def test_a_parameter_change_that_makes_bodies_overlap_is_refused() -> None:
    s = two(8.0)
    with pytest.raises(fsapio.InvalidArgumentError, match=OVERLAP):
        s.with_parameters({"metrics.body_radius": 4.5})


def test_formations_refuse_their_own_overlapping_radii_and_scenarios_the_default_radius() -> None:
    slots = [[0.0, 0.0, 0.0], [0.0, 3.0, 0.0]]
    with pytest.raises(
        fsapio.InvalidArgumentError, match=r"^slots: member 1 sits 3 m from member 0"
    ):
        fsapio.Formation(slots, [0, 0, 60], [500, 0, 60], radii=[2.0, 2.0])
    tight = fsapio.Formation([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [0, 0, 60], [500, 0, 60])
    with pytest.raises(fsapio.InvalidArgumentError, match=OVERLAP):
        fsapio.Scenario(formations=[tight])


@pytest.mark.parametrize("radius", [0.5, 1.0, 2.0])
def test_builders_refuse_a_circle_too_small_for_its_drones(radius: float) -> None:
    with pytest.raises(fsapio.FsapioError, match=OVERLAP):
        fsapio.Scenario.antipodal(10, radius)


def test_a_sweep_over_the_circle_radius_is_refused_at_the_bad_value(tmp_path: Path) -> None:
    spec = {
        "scenario": "antipodal",
        "controllers": ["apf"],
        "seeds": 1,
        "grid": {"swarm.radius": [200.0, 1.0]},
    }
    with pytest.raises(fsapio.FsapioError, match=rf"swarm\.radius = 1.0: .*{OVERLAP}"):
        fsapio.sweep(spec, out=tmp_path / "s")


def test_to_toml_never_writes_a_file_load_refuses(tmp_path: Path) -> None:
    for s in (two(2.0), two(8.0, radii=[4.0, 4.0]), fsapio.Scenario.paper()):
        path = tmp_path / "s.toml"
        path.write_text(s.to_toml())
        back = fsapio.Scenario.load(path)
        np.testing.assert_array_equal(back.positions, s.positions)
