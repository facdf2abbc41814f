"""The envs at their edges: Ctrl-C during a step, complex actions, two threads on one
env, seeds across the whole u64 range, bad observation_fields arguments."""

from __future__ import annotations

import json
import signal
import threading
import time
import traceback

import numpy as np
import pytest

import fsapio
from fsapio import _fsapio, envs

from .conftest import FAMILY


class _SignalDuringStep:
    """A stand-in for an env's native worlds that forwards every call and, at the first
    ``signals()`` after a step, raises SIGINT in this process: Ctrl-C arriving while
    the step's results are being gathered, after the native step has flown."""

    def __init__(self, worlds, raising=None) -> None:
        self._worlds = worlds
        self._raising = raising
        self._stepped = False

    def step(self, *args):
        self._worlds.step(*args)
        self._stepped = True

    def signals(self):
        if self._stepped:
            self._stepped = False
            if self._raising is None:
                signal.raise_signal(signal.SIGINT)
            else:
                raise self._raising
        return self._worlds.signals()

    def __getattr__(self, name):
        return getattr(self._worlds, name)


def _parallel_state(env):
    return env.world_state(), list(env.agents), env._active.copy()


@pytest.mark.parametrize("interruption", [None, RuntimeError("boom")])
def test_an_interrupted_parallel_step_is_not_applied(make_env, interruption) -> None:
    env = make_env()
    env.reset(seed=3)
    actions = {a: np.full(3, 0.5) for a in env.agents}
    env.step(actions)
    before = _parallel_state(env)
    real = env._worlds
    env._worlds = _SignalDuringStep(real, interruption)
    expected = KeyboardInterrupt if interruption is None else RuntimeError
    with pytest.raises(expected):
        env.step(actions)
    env._worlds = real
    after = _parallel_state(env)
    assert after[0] == before[0] and after[1] == before[1]
    assert np.array_equal(after[2], before[2])
    # completed or not applied: the step taken again is the step an uninterrupted
    # twin takes
    twin = make_env()
    twin.reset(seed=3)
    twin.step(actions)
    ours, theirs = env.step(actions), twin.step(actions)
    assert all(np.array_equal(ours[0][a], theirs[0][a]) for a in ours[0])
    assert ours[1:] == theirs[1:]


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_an_interrupted_vector_step_is_not_applied(frame, mode) -> None:
    """The interrupted step resets both worlds: before flying (next-step autoreset) or
    after (same-step, a second native call); either is taken back whole."""

    def make():
        return envs.vector_env(
            "antipodal",
            2,
            scenario_options=FAMILY,
            safety_model=frame,
            max_steps=3 if mode == "next_step" else 4,
            autoreset_mode=mode,
        )

    env, twin = make(), make()
    for e in (env, twin):
        e.reset(seed=8)
    actions = np.full((2, 6, 3), 0.25)
    for _ in range(3):  # the next step resets both worlds (next-step autoreset)
        env.step(actions)
        twin.step(actions)
    states = [env.world_state(w) for w in range(2)]
    generator = env.np_random.bit_generator.state
    real = env._worlds
    env._worlds = _SignalDuringStep(real)
    with pytest.raises(KeyboardInterrupt):
        env.step(actions)
    env._worlds = real
    assert [env.world_state(w) for w in range(2)] == states
    assert env.np_random.bit_generator.state == generator
    assert env.finished.all() == (mode == "next_step")
    ours, theirs = env.step(actions), twin.step(actions)
    assert np.array_equal(ours[0], theirs[0])
    assert [env.world_state(w) for w in range(2)] == [twin.world_state(w) for w in range(2)]


def _raised_inside_step(error: BaseException) -> bool:
    """Whether ``error`` came out of ``FsapioParallelEnv.step`` (rather than from the
    test's own lines between two steps)."""
    return any(
        frame.f_code.co_name == "step" and frame.f_code.co_filename.endswith("parallel.py")
        for frame, _ in traceback.walk_tb(error.__traceback__)
    )


def test_real_ctrl_c_during_steps_leaves_either_the_step_or_nothing(frame) -> None:
    """SIGINT from another thread at random moments of a loop of steps of 300 drones.
    Every interruption leaves the env consistent: the world has flown the steps that
    returned, or one more when the signal came in the few bytecodes after a step's work
    was done (its lock's release, its return, the loop's count: the caller's window, as
    for any Python call); never a half-applied step. The signals that land during the
    native step (most of the time is spent there) are undone: step raised, the world
    stayed."""
    env = envs.parallel_env(
        "antipodal", scenario_options={"n": 300, "radius": 400.0}, safety_model=frame
    )
    env.reset(seed=0)
    actions = {a: np.zeros(3) for a in env.agents}
    rng = np.random.default_rng(0)
    undone = 0
    for _ in range(12):
        counted = json.loads(env.world_state())["step_index"]
        fired = threading.Event()

        def fire(fired=fired) -> None:
            signal.raise_signal(signal.SIGINT)
            fired.set()

        timer = threading.Timer(float(rng.uniform(0.0, 0.02)), fire)
        try:
            timer.start()  # inside: with a delay near 0 the signal may come at once
            while True:
                env.step(actions)
                counted += 1
                if fired.wait(0.0):
                    time.sleep(0.05)  # the handler runs at the next bytecode check
        except KeyboardInterrupt as error:
            timer.join()
            now = json.loads(env.world_state())["step_index"]
            assert now in (counted, counted + 1)
            undone += now == counted and _raised_inside_step(error)
        # and the env steps on from where it is
        env.step(actions)
        assert json.loads(env.world_state())["step_index"] in (counted + 1, counted + 2)
        assert env.agents == env.possible_agents
    assert undone > 0


def test_complex_actions_are_refused_naming_actions(make_env, frame) -> None:
    env = make_env()
    env.reset(seed=0)
    actions = {a: np.zeros(3) for a in env.agents}
    actions["drone_3"] = np.array([1.0 + 1e-9j, 0.0, 0.0])
    with pytest.raises(TypeError, match=r"actions\['drone_3'\] must be real"):
        env.step(actions)
    with pytest.raises(TypeError, match=r"actions\['drone_0'\] must be real"):
        env.step({**actions, "drone_0": [1j, 0, 0]})
    vec = envs.vector_env("antipodal", 2, scenario_options=FAMILY, safety_model=frame)
    vec.reset(seed=0)
    with pytest.raises(TypeError, match="actions must be real"):
        vec.step(np.zeros((2, 6, 3), dtype=complex))
    single = envs.FsapioEnv("antipodal", scenario_options=FAMILY, safety_model=frame)
    single.reset(seed=0)
    with pytest.raises(TypeError, match="action must be real"):
        single.step(np.zeros((6, 3), dtype=np.complex64))
    assert json.loads(env.world_state())["step_index"] == 0


def test_two_threads_on_one_env_get_a_clear_error(make_env) -> None:
    env = make_env()
    env.reset(seed=0)
    with env._guard.exclusive("step"):
        errors = []

        def other() -> None:
            try:
                env.step({a: np.zeros(3) for a in env.possible_agents})
            except Exception as error:
                errors.append(error)

        thread = threading.Thread(target=other)
        thread.start()
        thread.join()
    (error,) = errors
    assert isinstance(error, envs.EnvInUseError)
    assert isinstance(error, fsapio.FsapioError) and isinstance(error, RuntimeError)
    assert "not thread-safe" in str(error) and "step()" in str(error)
    env.step({a: np.zeros(3) for a in env.agents})  # usable again once the other call ended


def test_concurrent_steps_raise_env_in_use_never_already_borrowed(frame) -> None:
    """Two threads stepping one env of 400 drones (each native step releases the GIL):
    the loser of each race gets EnvInUseError; the native Worlds, stepped directly
    from two threads, says the same instead of PyO3's "Already borrowed"."""
    env = envs.parallel_env(
        "antipodal", scenario_options={"n": 400, "radius": 500.0}, safety_model=frame
    )
    env.reset(seed=0)
    actions = {a: np.zeros(3) for a in env.agents}
    rows = np.zeros((1, 400, 3))
    controlled = np.ones((1, 400), dtype=bool)
    for call in (lambda: env.step(actions), lambda: env._worlds.step(rows, controlled, [])):
        outcomes: list[str] = []
        start = threading.Barrier(2)

        def run(call=call, outcomes=outcomes, start=start) -> None:
            start.wait()
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline and "in use" not in outcomes:
                try:
                    call()
                    outcomes.append("stepped")
                except envs.EnvInUseError as error:
                    assert "not thread-safe" in str(error)
                    outcomes.append("in use")
                except Exception as error:
                    outcomes.append(f"{type(error).__name__}: {error}")

        threads = [threading.Thread(target=run) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert "in use" in outcomes
        assert set(outcomes) <= {"stepped", "in use"}, outcomes


def test_seeds_a_2_to_the_63_apart_give_different_episodes(make_env) -> None:
    env = make_env()
    firsts = []
    for seed in (5, 5 + 2**63):
        env.reset(seed=seed)
        firsts.append([env.reset()[0]["drone_0"] for _ in range(3)])
    assert all(not np.array_equal(a, b) for a, b in zip(*firsts, strict=True))


def test_out_of_range_seeds_are_refused_naming_seed(make_env, frame) -> None:
    env = make_env()
    for bad in (-1, 2**64):
        with pytest.raises(fsapio.OutOfRangeError, match=r"seed must be in \[0, 2\*\*64 - 1\]"):
            env.reset(seed=bad)
    with pytest.raises(TypeError, match="seed"):
        env.reset(seed=1.5)  # type: ignore[arg-type]
    env.reset(seed=2**64 - 1)  # the largest is an episode like any other
    vec = envs.vector_env("antipodal", 3, scenario_options=FAMILY, safety_model=frame)
    with pytest.raises(fsapio.OutOfRangeError, match=r"seed \+ w"):
        vec.reset(seed=2**64 - 2)
    with pytest.raises(fsapio.OutOfRangeError, match=r"seed\[1\]"):
        vec.reset(seed=[0, -3, 1])
    obs, _ = vec.reset(seed=2**64 - 3)
    assert obs.shape[0] == 3


def test_observation_fields_refuses_bad_arguments(frame) -> None:
    with pytest.raises(fsapio.OutOfRangeError, match="k must be in"):
        envs.observation_fields(-1, 8)
    with pytest.raises(fsapio.OutOfRangeError, match="k must be in"):
        envs.observation_fields(65, 8)
    with pytest.raises(fsapio.OutOfRangeError, match="n_indicators"):
        envs.observation_fields(4, 0)
    with pytest.raises(TypeError, match="k must be an integer"):
        envs.observation_fields(2.5, 8)  # type: ignore[arg-type]
    m = len(fsapio.Scenario.antipodal(n=3).indicator_names)  # 9: with closest_approach
    fields = envs.observation_fields(3, m)
    assert fields["indicators"].stop == 14 + 7 * 3 + m  # D = 14 + 7k + M
    native = {
        name: (a, b)
        for name, a, b in _fsapio.Worlds(
            [fsapio.Scenario.antipodal(n=3)._native],
            [0],
            "fsa-apf",
            fsapio.runs.calibrated_frame(fsapio.Scenario.antipodal(n=3))._native,
            3,
            False,
            False,
        ).fields
    }
    assert {name: (s.start, s.stop) for name, s in fields.items()} == native
