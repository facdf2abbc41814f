"""Files edited by hand are refused with the file, array or field named: a frame
whose standard deviation was set to 0 (it would drop an indicator from every score),
and a saved result whose arrays disagree in drone count or snapshots."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fsapio


@pytest.fixture(scope="module")
def result() -> fsapio.SimResult:
    s = fsapio.Scenario.antipodal(8).with_parameters({"sim.duration": 4.0})
    return fsapio.simulate(s, "apf", record_every=10)


def test_a_frame_with_a_standard_deviation_set_to_zero_is_refused(result: fsapio.SimResult) -> None:
    text = result.safety_model.to_json()
    assert fsapio.SafetyModel.from_json(text).to_json() == text
    for j in range(3):
        data = json.loads(text)
        data["stds"][j] = 0.0
        with pytest.raises(
            fsapio.SafetyModelJsonError, match=rf"stds\[{j}\] = 0 makes column {j} constant"
        ):
            fsapio.SafetyModel.from_json(json.dumps(data))


def test_a_genuinely_constant_column_still_round_trips() -> None:
    rows = np.random.default_rng(3).random((50, 8))
    rows[:, 4] = 2.5  # constant: std 0, no weight in any loading
    model = fsapio.SafetyModel.fit(rows)
    back = fsapio.SafetyModel.from_json(model.to_json())
    np.testing.assert_array_equal(back.score(rows), model.score(rows))


def _rewrite(source: Path, target: Path, change: dict[str, np.ndarray]) -> None:
    with np.load(source, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays.update(change)
    np.savez_compressed(target, **arrays)


@pytest.mark.parametrize(
    ("name", "cut"),
    [
        ("positions", lambda a: a[:, :3]),
        ("velocities", lambda a: a[:, :7]),
        ("scores", lambda a: a[:-1]),
        ("zones", lambda a: a[:, :3]),
        ("indicators", lambda a: a[:, 1:]),
        ("times", lambda a: a[:-2]),
    ],
)
def test_a_saved_result_whose_arrays_disagree_is_refused_naming_the_array(
    tmp_path: Path, result: fsapio.SimResult, name: str, cut
) -> None:  # type: ignore[no-untyped-def]
    good = tmp_path / "good.npz"
    result.save(good)
    assert fsapio.load(good).positions.shape == result.positions.shape
    bad = tmp_path / "bad.npz"
    with np.load(good, allow_pickle=False) as data:
        original = data[name]
    _rewrite(good, bad, {name: cut(original)})
    assert zipfile.is_zipfile(bad)
    with pytest.raises(
        fsapio.InvalidArgumentError, match=r"bad\.npz: .* has shape .*the file was cut or edited"
    ):
        fsapio.load(bad)


def test_messages_name_the_argument_at_fault() -> None:
    with pytest.raises(
        fsapio.ShapeError, match=r"^positions has shape \(3, 2\); expected \(N, 3\)"
    ):
        fsapio.Scenario(np.zeros((3, 2)), goals=np.zeros((3, 3)))
    sim = fsapio.Simulation(
        fsapio.Scenario.antipodal(4), "apf", safety_model=fsapio.SafetyModel.fit(np.eye(8)[:4] + 1)
    )
    for n in (2**64, 2**63):
        with pytest.raises(fsapio.TooLargeError, match=rf"^n = {n} is beyond the limit"):
            sim.step(n)
    assert sim.step_index == 0
