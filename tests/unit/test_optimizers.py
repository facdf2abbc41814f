"""fsapio.pio_minimize and fsapio.pso_minimize: accuracy on standard functions (a
smaller version of crates/fsapio-core/tests/standard_functions.rs), the result, the
callback contract (exceptions unchanged, non-finite values, conversions), bounds, the
unit sphere, determinism, and every error path."""

from __future__ import annotations

import re

import numpy as np
import pytest

import fsapio

NAN, INF = float("nan"), float("inf")

OPTIMISERS = {
    "improved": lambda fun, x0, **kw: fsapio.pio_minimize(fun, x0, **kw),
    "canonical": lambda fun, x0, **kw: fsapio.pio_minimize(fun, x0, variant="canonical", **kw),
    "pso": lambda fun, x0, **kw: fsapio.pso_minimize(fun, x0, **kw),
}
DEFAULT_NFEV = {"improved": 2269, "canonical": 2116, "pso": 3620}


def problem(kind, n, seed, rotated):
    """f(x) = g(Q(x − o) + z*), minimum 0 at x = o (o uniform in [−1, 1]ⁿ)."""
    rng = np.random.default_rng(seed)
    shift = rng.uniform(-1.0, 1.0, n)
    rotation = np.linalg.qr(rng.standard_normal((n, n)))[0] if rotated else np.eye(n)

    def f(x):
        z = rotation @ (x - shift)
        if kind == "sphere":
            return float(z @ z)
        if kind == "rosenbrock":
            z = z + 1.0
            return float(np.sum(100.0 * (z[1:] - z[:-1] ** 2) ** 2 + (1.0 - z[:-1]) ** 2))
        return float(10.0 * n + np.sum(z**2 - 10.0 * np.cos(2.0 * np.pi * z)))

    return f, shift


# (function, n, bound on the final cost for PIO, for PSO), from x0 = 0, seeds 0–4.
STANDARD = [
    ("sphere", 2, 1e-10, 1e-14),
    ("sphere", 5, 5e-2, 1e-9),
    ("rosenbrock", 2, 1.0, 1e-3),
    ("rastrigin", 2, 2.5, 2.5),
]


@pytest.mark.parametrize("name", OPTIMISERS)
@pytest.mark.parametrize("rotated", [False, True], ids=["shifted", "rotated"])
@pytest.mark.parametrize("case", STANDARD, ids=[f"{c[0]}-{c[1]}" for c in STANDARD])
def test_standard_functions(name, rotated, case):
    kind, n, pio_bound, pso_bound = case
    bound = pso_bound if name == "pso" else pio_bound
    for seed in range(5):
        f, optimum = problem(kind, n, 100 + seed, rotated)
        result = OPTIMISERS[name](f, np.zeros(n), seed=seed)
        assert result.fun <= bound, (seed, result.fun)
        assert result.fun == f(result.x)
        if kind == "sphere":
            assert np.linalg.norm(result.x - optimum) <= np.sqrt(bound)


@pytest.mark.parametrize("name", OPTIMISERS)
def test_result_fields(name):
    f, _ = problem("rosenbrock", 3, 7, True)
    calls = []
    result = OPTIMISERS[name](lambda x: calls.append(x.copy()) or f(x), [0.1, 0.2, 0.3])
    assert isinstance(result, fsapio.OptimizeResult)
    assert isinstance(result.x, np.ndarray) and result.x.dtype == np.float64
    assert result.x.shape == (3,)
    assert type(result.fun) is float and type(result.nfev) is int and type(result.nit) is int
    # The repaired PIO does not re-evaluate a pigeon that did not move: at most the budget.
    assert result.nfev == len(calls) <= DEFAULT_NFEV[name]
    assert result.nit == 180
    assert result.history.shape == (180,) and result.history.dtype == np.float64
    assert np.all(np.diff(result.history) <= 0.0)
    assert result.history[-1] == result.fun
    best = min(calls, key=f)
    assert f(best) == result.fun
    assert "OptimizeResult(fun=" in repr(result)
    with pytest.raises(AttributeError):
        result.fun = 0.0  # type: ignore[misc]


def test_budgets_of_smaller_runs():
    sphere = lambda x: float(x @ x)  # noqa: E731
    small = fsapio.pio_minimize(sphere, [1.0], population=7, map_compass_iters=3, landmark_iters=5)
    # 7 + 3·7 + (4 + 3 + 3 + 3 + 3): never fewer than 3 pigeons in the improved landmark phase.
    assert small.nfev == 7 + 21 + 16 and small.nit == 8
    canonical = fsapio.pio_minimize(
        sphere, [1.0], population=7, map_compass_iters=3, landmark_iters=5, variant="canonical"
    )
    assert canonical.nfev == 7 + 21 + (4 + 2 + 1 + 1 + 1)
    assert fsapio.pio_minimize(sphere, [1.0], population=1, variant="canonical").nit == 180
    none = fsapio.pio_minimize(sphere, [1.0], map_compass_iters=0, landmark_iters=0)
    assert (none.nfev, none.nit, none.history.shape) == (20, 0, (0,))
    assert fsapio.pso_minimize(sphere, [1.0], population=4, iters=0).nfev == 4
    assert fsapio.pso_minimize(sphere, [1.0], population=3, iters=10).nfev == 33


@pytest.mark.parametrize("name", OPTIMISERS)
def test_the_same_seed_gives_the_same_result(name):
    f, _ = problem("rastrigin", 4, 3, True)
    a, b = OPTIMISERS[name](f, np.zeros(4), seed=12), OPTIMISERS[name](f, np.zeros(4), seed=12)
    assert a.x.tobytes() == b.x.tobytes() and a.history.tobytes() == b.history.tobytes()
    assert a.fun == b.fun and a.nfev == b.nfev
    c = OPTIMISERS[name](f, np.zeros(4), seed=13)
    assert c.history.tobytes() != a.history.tobytes()


@pytest.mark.parametrize("name", OPTIMISERS)
def test_fun_gets_a_fresh_float64_vector_it_may_modify(name):
    f, _ = problem("sphere", 3, 1, False)
    seen = []

    def vandal(x):
        seen.append((type(x), x.dtype, x.shape, x.flags.writeable))
        value = f(x)
        x[:] = 1e6  # must not leak into the optimiser
        return value

    assert OPTIMISERS[name](vandal, np.zeros(3), seed=2).x.tobytes() == (
        OPTIMISERS[name](f, np.zeros(3), seed=2).x.tobytes()
    )
    assert set(seen) == {(np.ndarray, np.dtype(np.float64), (3,), True)}


class CostRefused(Exception):
    pass


class Abort(BaseException):
    pass


@pytest.mark.parametrize("name", OPTIMISERS)
@pytest.mark.parametrize("stop_at", [1, 20, 2050])
@pytest.mark.parametrize("exception_class", [CostRefused, ZeroDivisionError, Abort])
def test_an_exception_in_fun_propagates_unchanged_and_stops_the_run(name, stop_at, exception_class):
    raised = exception_class("refused at call", stop_at)
    calls = []

    def fun(x):
        calls.append(1)
        if len(calls) == stop_at:
            raise raised
        return float(x @ x)

    with pytest.raises(exception_class) as info:
        OPTIMISERS[name](fun, [1.0, 2.0])
    assert info.value is raised
    assert len(calls) == stop_at


@pytest.mark.parametrize("name", OPTIMISERS)
@pytest.mark.parametrize("bad", [NAN, INF, -INF, np.float64("nan")])
def test_a_non_finite_cost_is_a_value_error_naming_the_point(name, bad):
    points = []

    def fun(x):
        points.append(x.copy())
        return bad if len(points) == 25 else float(x @ x)

    with pytest.raises(ValueError, match=r"^fun returned (nan|inf|-inf) at x = \[") as info:
        OPTIMISERS[name](fun, [0.5, -0.25])
    assert len(points) == 25
    shown = re.search(r"x = \[(.*)\]", str(info.value)).group(1)
    assert np.array_equal(np.array([float(v) for v in shown.split(",")]), points[-1])
    assert f"fun returned {'nan' if np.isnan(bad) else bad}" in str(info.value)


@pytest.mark.parametrize("name", OPTIMISERS)
@pytest.mark.parametrize("value", [3, np.float32(1.5), np.int64(2), np.array(0.25), True], ids=repr)
def test_real_number_returns_are_accepted(name, value):
    result = OPTIMISERS[name](lambda x: value, [1.0], population=3, seed=0)
    assert result.fun == float(value)


@pytest.mark.parametrize("name", OPTIMISERS)
@pytest.mark.parametrize(
    ("value", "type_name"),
    [("1.0", "str"), (None, "NoneType"), (1j, "complex"), (np.array([1.0]), "ndarray")],
    ids=repr,
)
def test_a_non_number_return_is_a_type_error_naming_fun(name, value, type_name):
    with pytest.raises(TypeError, match=f"fun must return a real number; got {type_name}"):
        OPTIMISERS[name](lambda x: value, [1.0])


@pytest.mark.parametrize("name", OPTIMISERS)
def test_every_evaluated_point_is_within_the_bounds(name):
    bounds = [(-0.5, 0.2), (-0.5, 0.5), (0.0, 0.0)]
    low, high = np.array(bounds).T
    for x0 in ([0.0, 0.0, 0.0], [5.0, -5.0, 3.0]):
        points = []

        def fun(x, points=points):
            points.append(x.copy())
            return float(np.sum((x - [1.0, 0.3, 1.0]) ** 2))

        result = OPTIMISERS[name](fun, x0, bounds=bounds, seed=4)
        points = np.array(points)
        assert np.all(points >= low) and np.all(points <= high)
        assert np.array_equal(points[0], np.clip(x0, low, high))  # x0 clipped first
        if x0[0] == 0.0:
            assert result.x[0] == pytest.approx(0.2, abs=1e-6)
            assert result.x[1] == pytest.approx(0.3, abs=1e-3)
    tuple_bounds = OPTIMISERS[name](lambda x: float(x @ x), [1.0], bounds=((-1, 2),)).x
    assert -1.0 <= tuple_bounds[0] <= 2.0


@pytest.mark.parametrize("name", OPTIMISERS)
def test_unit_sphere_keeps_every_evaluated_point_on_the_sphere(name):
    target = np.array([-0.5, 0.6, np.sqrt(0.39)])
    norms = []

    def fun(u):
        norms.append(np.linalg.norm(u))
        return float((1.0 - u @ target) / 2.0)

    result = OPTIMISERS[name](fun, [3.0, 4.0, 0.0], unit_sphere=True, seed=1)
    assert np.max(np.abs(np.array(norms) - 1.0)) < 1e-15
    assert result.fun < 1e-9
    assert np.allclose(result.x, target, atol=1e-4)
    zero = OPTIMISERS[name](fun, [0.0, 0.0, 0.0], unit_sphere=True, init_spread=0.0)
    assert np.linalg.norm(zero.x) == pytest.approx(1.0)


def sphere(x):
    return float(x @ x)


def pio(**kwargs):
    return lambda: fsapio.pio_minimize(sphere, kwargs.pop("x0", [1.0, 2.0]), **kwargs)


def pso(**kwargs):
    return lambda: fsapio.pso_minimize(sphere, kwargs.pop("x0", [1.0, 2.0]), **kwargs)


ERROR_CASES = {
    "pio fun not callable": (
        lambda: fsapio.pio_minimize(3, [1.0]),
        TypeError,
        ["fun must be callable; got int"],
    ),
    "pso fun not callable": (
        lambda: fsapio.pso_minimize("f", [1.0]),
        TypeError,
        ["fun must be callable; got str"],
    ),
    "x0 2-D": (pio(x0=np.zeros((2, 2))), ValueError, ["x0 has shape (2, 2); expected (n,)"]),
    "x0 scalar": (pso(x0=1.0), ValueError, ["x0 has shape ()"]),
    "x0 empty": (pio(x0=[]), ValueError, ["x0 must have at least one component"]),
    "x0 nan": (pio(x0=[0.0, NAN]), ValueError, ["x0", "non-finite", "nan", "index 1"]),
    "x0 inf": (pso(x0=[INF]), ValueError, ["x0", "non-finite", "inf"]),
    "x0 str": (pio(x0="ab"), TypeError, ["x0"]),
    "bounds too few pairs": (
        pio(bounds=[(0, 1)]),
        ValueError,
        ["bounds has shape (1, 2); expected (2, 2)"],
    ),
    "bounds not pairs": (
        pso(bounds=[(0, 1, 2), (0, 1, 2)]),
        ValueError,
        ["bounds has shape (2, 3)"],
    ),
    "bounds flat": (pio(bounds=[0, 1]), ValueError, ["bounds has shape (2,)"]),
    "bounds nan": (pio(bounds=[(0, 1), (NAN, 1)]), ValueError, ["bounds must be finite", "pair 1"]),
    "bounds inf": (pso(bounds=[(0, INF), (0, 1)]), ValueError, ["pair 0 has high = inf"]),
    "bounds array nan": (
        pio(bounds=np.array([[0, 1], [NAN, 1]])),
        ValueError,
        ["pair 1 has low = nan"],
    ),
    "bounds low > high": (
        pio(bounds=[(0, 1), (2, 1)]),
        ValueError,
        ["bounds: lower[1] = 2 exceeds upper[1] = 1"],
    ),
    "bounds None entry": (
        pso(bounds=[(None, 1), (0, 1)]),
        ValueError,
        ["bounds must be finite; pair 0 has low = None"],
    ),
    "bounds scalar": (
        pio(x0=[1.0], bounds=1.0),
        ValueError,
        ["bounds has shape (); expected (1, 2)"],
    ),
    "variant unknown": (
        pio(variant="fast"),
        ValueError,
        ["variant must be 'improved' or 'canonical'; got 'fast'"],
    ),
    "variant not a str": (pio(variant=1), ValueError, ["variant must be", "got 1"]),
    "population 0": (pio(population=0), ValueError, ["population must be >= 1; got 0"]),
    "improved population 2": (
        pio(population=2),
        ValueError,
        ["population must be >= 3 for the improved variant", "got 2"],
    ),
    "canonical population 0": (pio(population=0, variant="canonical"), ValueError, ["population"]),
    "pso population 0": (pso(population=0), ValueError, ["population must be >= 1; got 0"]),
    "population float": (pio(population=20.0), TypeError, ["population must be an integer"]),
    "population bool": (pso(population=True), TypeError, ["population must be an integer"]),
    "map_compass_iters -1": (
        pio(map_compass_iters=-1),
        ValueError,
        ["map_compass_iters must be >= 0; got -1"],
    ),
    "landmark_iters -1": (pio(landmark_iters=-1), ValueError, ["landmark_iters must be >= 0"]),
    "landmark_iters str": (pio(landmark_iters="8"), TypeError, ["landmark_iters"]),
    "iters -5": (pso(iters=-5), ValueError, ["iters must be >= 0; got -5"]),
    "iters float": (pso(iters=1.5), TypeError, ["iters must be an integer"]),
    "seed negative": (pio(seed=-1), ValueError, ["seed must be in [0, 2**64 - 1]"]),
    "seed too large": (pso(seed=2**64), ValueError, ["seed"]),
    "seed float": (pio(seed=1.0), TypeError, ["seed must be an integer"]),
    "map_compass_factor negative": (
        pio(map_compass_factor=-0.02),
        ValueError,
        ["map_compass_factor must be finite and >= 0"],
    ),
    "map_compass_factor nan": (pio(map_compass_factor=NAN), ValueError, ["map_compass_factor"]),
    "map_compass_factor str": (pio(map_compass_factor="x"), TypeError, ["map_compass_factor"]),
    "pio init_spread negative": (pio(init_spread=-0.3), ValueError, ["init_spread"]),
    "pso init_spread inf": (pso(init_spread=INF), ValueError, ["init_spread"]),
    "unit_sphere int": (pio(unit_sphere=1), TypeError, ["unit_sphere must be a bool"]),
    "pso unit_sphere str": (pso(unit_sphere="yes"), TypeError, ["unit_sphere must be a bool"]),
}


@pytest.mark.parametrize("case", ERROR_CASES.values(), ids=ERROR_CASES.keys())
def test_error_type_and_message(case):
    call, exception, substrings = case
    with pytest.raises(exception) as info:
        call()
    for expected in substrings:
        assert expected in str(info.value), f"{expected!r} not in {str(info.value)!r}"


def test_valid_edge_parameters_are_accepted():
    assert fsapio.pio_minimize(sphere, [1.0], population=3).nfev == 3 + 300 + 240
    assert fsapio.pio_minimize(sphere, [1.0], population=1, variant="canonical").x.shape == (1,)
    assert fsapio.pio_minimize(sphere, [1.0], map_compass_factor=0.0, init_spread=0.0).fun == 1.0
    assert fsapio.pso_minimize(sphere, np.array([1]), seed=2**64 - 1, bounds=[(1, 1)]).fun == 1.0
    assert fsapio.pso_minimize(sphere, [1.0], unit_sphere=np.bool_(True)).fun == 1.0
    assert fsapio.PIO_VARIANTS == ("improved", "canonical")


def test_native_functions_validate_on_their_own():
    """The native module checks what the wrappers check (it is importable too)."""
    from fsapio import _fsapio

    common = dict(bounds=None, seed=0, init_spread=0.3, unit_sphere=False)
    pio_args = dict(
        population=20, map_compass_iters=1, landmark_iters=1, map_compass_factor=0.02, **common
    )
    with pytest.raises(
        ValueError, match='variant: unknown value "x"; the values are improved, canonical'
    ):
        _fsapio.pio_minimize(sphere, np.ones(2), variant="x", **pio_args)
    with pytest.raises(TypeError, match="fun must be callable; got int"):
        _fsapio.pso_minimize(1, np.ones(2), population=2, iters=1, **common)
    with pytest.raises(ValueError, match="x0"):
        _fsapio.pio_minimize(sphere, np.array([NAN]), variant="improved", **pio_args)
    with pytest.raises(ValueError, match="bounds"):
        _fsapio.pso_minimize(
            sphere,
            np.ones(2),
            population=2,
            iters=1,
            **{**common, "bounds": (np.ones(3), np.ones(3))},
        )
