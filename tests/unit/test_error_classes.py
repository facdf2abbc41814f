"""One Python exception class per core error variant, all ValueErrors, created by the
native module; and ConfigError(file, key, problem) with its attributes and message."""

import numpy as np
import pytest

import fsapio
from fsapio import _fsapio

CORE_ERRORS = [
    fsapio.ShapeError,
    fsapio.NonFiniteError,
    fsapio.TooLargeError,
    fsapio.OutOfRangeError,
    fsapio.InvalidArgumentError,
    fsapio.EigenError,
    fsapio.SafetyModelJsonError,
]


@pytest.mark.parametrize("cls", CORE_ERRORS)
def test_every_core_error_is_an_fsapio_error_and_a_value_error(cls):
    assert issubclass(cls, fsapio.FsapioError)
    assert issubclass(cls, ValueError)
    assert cls.__module__ == "fsapio"
    assert getattr(_fsapio, cls.__name__) is cls


def test_config_error_is_a_value_error_and_an_fsapio_error():
    assert issubclass(fsapio.ConfigError, ValueError)
    assert issubclass(fsapio.ConfigError, fsapio.FsapioError)
    assert _fsapio.ConfigError is fsapio.ConfigError


def test_one_tree_under_fsapio_error():
    import fsapio.envs

    assert fsapio.FsapioError.__bases__ == (Exception,)
    assert issubclass(fsapio.InternalError, fsapio.FsapioError)
    assert not issubclass(fsapio.InternalError, (ValueError, RuntimeError))
    assert issubclass(fsapio.SweepError, fsapio.FsapioError)
    assert issubclass(fsapio.envs.EnvInUseError, fsapio.FsapioError)
    from fsapio._result_dir import ResultDirError

    assert issubclass(ResultDirError, fsapio.FsapioError) and issubclass(ResultDirError, ValueError)


@pytest.mark.parametrize(
    ("call", "cls"),
    [
        (lambda: fsapio.simulate("nosuch"), fsapio.InvalidArgumentError),
        (lambda: fsapio.compare("paper", runs=0), fsapio.InvalidArgumentError),
        (lambda: fsapio.compare("paper", ["apf"], runs=10**6), fsapio.TooLargeError),
        (
            lambda: fsapio.compare("paper", ["apf"], runs=2, baseline="pso"),
            fsapio.InvalidArgumentError,
        ),
        (lambda: fsapio.simulate("paper", record_every=0), fsapio.InvalidArgumentError),
    ],
)
def test_the_library_raises_its_own_errors_which_stay_value_errors(call, cls):
    with pytest.raises(cls) as info:
        call()
    assert isinstance(info.value, ValueError)


def test_shape_error_names_the_argument():
    with pytest.raises(fsapio.ShapeError, match=r"positions has shape \(2, 2\); expected \(N, 3\)"):
        _fsapio.indicators(
            np.zeros((2, 2)),
            np.zeros((2, 3)),
            perception_radius=300.0,
            tau=2.0,
            k_r=15.0,
            d0=200.0,
            max_neighbors=None,
            obstacles=[],
        )


def test_non_finite_and_too_large_positions():
    bad = np.zeros((2, 3))
    bad[1, 2] = np.nan
    with pytest.raises(fsapio.NonFiniteError, match="positions"):
        fsapio.indicators(bad, np.zeros((2, 3)))
    bad[1, 2] = 1e10
    with pytest.raises(fsapio.TooLargeError, match="positions"):
        fsapio.indicators(bad, np.zeros((2, 3)))


def test_out_of_range_variance_threshold():
    with pytest.raises(fsapio.OutOfRangeError, match="variance_threshold"):
        fsapio.pca_score(np.arange(12.0).reshape(4, 3), variance_threshold=1.5)


def test_safety_model_json_error():
    with pytest.raises(fsapio.SafetyModelJsonError, match="invalid safety model JSON"):
        fsapio.SafetyModel.from_json("{}")


def test_invalid_argument_error_for_an_unknown_controller():
    with pytest.raises(fsapio.InvalidArgumentError, match="unknown controller"):
        fsapio.simulate(fsapio.Scenario.antipodal(2, 10.0), "orca2")


def test_except_value_error_still_catches_them():
    with pytest.raises(ValueError, match="variance_threshold"):
        fsapio.pca_score(np.arange(12.0).reshape(4, 3), variance_threshold=0.0)


def test_config_error_attributes_and_message():
    err = fsapio.ConfigError("a.toml", "drones.positions[2]", "must be finite")
    assert (err.file, err.key, err.problem) == ("a.toml", "drones.positions[2]", "must be finite")
    assert str(err) == "a.toml: drones.positions[2]: must be finite"
    whole = fsapio.ConfigError("b.csv", None, "empty file")
    assert whole.key is None
    assert str(whole) == "b.csv: empty file"
    keyword = fsapio.ConfigError(file="c.toml", key="sim.dt", problem="must be > 0")
    assert str(keyword) == "c.toml: sim.dt: must be > 0"
    with pytest.raises(TypeError):
        fsapio.ConfigError("only a file")


def test_a_bad_scenario_file_raises_config_error_naming_file_and_key():
    with pytest.raises(fsapio.ConfigError) as info:
        fsapio.scenario_file.loads_scenario("[sim]\ndt = -1.0\n", source="bad.toml")
    assert info.value.file == "bad.toml"
    assert str(info.value).startswith("bad.toml: ")
