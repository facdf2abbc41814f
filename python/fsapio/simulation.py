"""Stepping a simulation from Python: [`Simulation`][fsapio.Simulation], for users who couple fsapio
to other code (reinforcement learning, their own controllers)."""

from __future__ import annotations

import threading
import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float_array
from fsapio._limits import MAX_SEED
from fsapio._progress import ProgressArg, check_progress, step_progress
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario
from fsapio.scenario_file import loads_scenario


def unreachable_goals(scenario: Scenario) -> list[tuple[int, int, float, float]]:
    """The pairs of drones whose final targets (goals or formation slots) lie closer together
    than the separation the safety filter keeps, D_s = r_i + r_j + ``filter.margin``.

    With the filter on, they cannot both reach their targets (one parks short, by up to
    D_s − distance); the run reports their count as the metric ``filter_unreachable_goals``.

    Parameters
    ----------
    scenario
        The scenario whose targets are checked.

    Returns
    -------
    list of tuple
        ``(i, j, distance, D_s)`` in m, i < j, in pair order.
    """
    return list(scenario._native.unreachable_goals())


def warn_unreachable_goals(scenario: Scenario, controller: str) -> None:
    """A ``UserWarning`` naming the drones and distances of
    [`unreachable_goals`][fsapio.unreachable_goals] when ``controller`` flies through the safety
    filter (``cbf``, or ``filter.cbf``)."""
    if controller != "cbf" and not scenario.parameters()["filter.cbf"]:
        return
    pairs = unreachable_goals(scenario)
    if not pairs:
        return
    shown = ", ".join(f"{i}–{j} {d:.1f} m < {s:.1f} m" for i, j, d, s in pairs[:10])
    more = f" and {len(pairs) - 10} more" if len(pairs) > 10 else ""
    warnings.warn(
        f"{len(pairs)} pair(s) of final targets lie closer than the safety filter's separation "
        f"r_i + r_j + filter.margin (drones {shown}{more}): with the filter on, these drones "
        "cannot all reach their targets; lower filter.margin or space the goals",
        UserWarning,
        stacklevel=3,
    )


class Simulation:
    """A simulation advanced step by step; the same engine as [`fsapio.simulate`][fsapio.simulate].

    It starts at the scenario's initial state (time 0) with the same frozen frame,
    controller and random stream that [`fsapio.simulate`][fsapio.simulate] would use, so
    ``step()`` called k times reaches exactly (bit for bit) the state ``simulate`` records
    at step k.

    The state properties ([`positions`][fsapio.Simulation.positions],
    [`velocities`][fsapio.Simulation.velocities],
    [`accelerations`][fsapio.Simulation.accelerations], [`scores`][fsapio.Simulation.scores],
    [`zones`][fsapio.Simulation.zones], [`indicators`][fsapio.Simulation.indicators]) return
    fresh numpy arrays: copies, which later steps do not change and whose changes do not
    reach the simulation. Use [`set_accelerations`][fsapio.Simulation.set_accelerations] to
    act on it.

    Ctrl-C interrupts the calibration and [`step`][fsapio.Simulation.step] within about 50 ms
    (``KeyboardInterrupt``); an interrupted ``step(n)`` leaves the simulation at the last
    step it finished ([`step_index`][fsapio.Simulation.step_index]).

    Threads: calls on one simulation are serialised by a lock, so a second thread that
    reads [`positions`][fsapio.Simulation.positions] while another steps waits for that
    step to finish (the GIL is released meanwhile); to step in parallel, give each thread
    its own simulation ([`copy`][fsapio.Simulation.copy]).

    Parameters
    ----------
    scenario
        A [`Scenario`][fsapio.Scenario] or a built-in name.
    controller
        One of [`fsapio.CONTROLLER_NAMES`][fsapio.CONTROLLER_NAMES] except ``"orca"``.
    seed
        Seeds the controller's random stream.
    safety_model
        The frozen frame; it must have the columns of the scenario's indicator rows (8 or
        10, 9 or 12 with the closest-approach columns of ``safety.columns``). Without it
        the simulation scores in [`fsapio.default_frame`][fsapio.default_frame]: the general frame
        shipped with fsapio (nothing to calibrate), or, with ``safety.frame = "scenario"`` or
        parameters the general frame was not fitted for, a frame calibrated first on plain-APF
        flights of the whole scenario (up to 8 of them, at most 4 million drone-steps in all
        but at least one whole flight; one flight beyond
        ``SIZE_LIMITS["calibration_drone_steps"]`` is refused; docs/zones.md) — seconds for
        the paper scenario, many minutes for thousands of drones (pass a saved frame to skip
        it).
    progress
        Reports the calibration's steps as [`fsapio.simulate`][fsapio.simulate] does (by
        default a bar on a terminal once it has lasted 2 s).

    Raises
    ------
    ValueError
        An unknown controller (or ``"orca"``), or a ``safety_model`` of the wrong width
        (naming ``safety_model``).

    Examples
    --------
    >>> import fsapio
    >>> scenario = fsapio.Scenario.antipodal(n=4)
    >>> sim = fsapio.Simulation(scenario, controller="fsa-pio")
    >>> sim.step(10)
    >>> sim.step_index, sim.positions.shape
    (10, (4, 3))
    >>> bool((sim.positions == fsapio.simulate(scenario, "fsa-pio").positions[10]).all())
    True
    """

    __slots__ = ("_lock", "_native", "controller", "scenario", "seed")

    def __init__(
        self,
        scenario: Scenario | str,
        controller: str = "fsa-apf",
        seed: int = 0,
        safety_model: SafetyModel | None = None,
        *,
        progress: ProgressArg = None,
    ) -> None:
        if isinstance(scenario, str):
            scenario = Scenario.named(scenario)
        if not isinstance(scenario, Scenario):
            raise TypeError(
                "scenario must be a fsapio.Scenario or a built-in name; "
                f"got {type(scenario).__name__}"
            )
        if not isinstance(controller, str) or controller not in _fsapio.CONTROLLER_NAMES:
            raise _fsapio.InvalidArgumentError(
                f"unknown controller {controller!r} for Simulation; the controllers are "
                f"{', '.join(_fsapio.CONTROLLER_NAMES)}"
            )
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise _fsapio.InvalidArgumentError(f"seed must be a non-negative int; got {seed!r}")
        if seed > MAX_SEED:
            raise _fsapio.InvalidArgumentError(
                f"seed must be in [0, 2**64 - 1 = {MAX_SEED}]; got {seed}"
            )
        if safety_model is not None and not isinstance(safety_model, SafetyModel):
            raise TypeError("safety_model must be a fsapio.SafetyModel")
        check_progress(progress)
        self._lock = threading.RLock()
        native_model = None if safety_model is None else safety_model._native
        # With a frame there is no calibration, so nothing long to report (and no bar
        # to build: an RL loop may construct simulations by the thousand).
        calibrating = progress if safety_model is None else False
        with step_progress(calibrating, f"{scenario.name} · calibration") as report:
            self._native = _fsapio.Simulation(
                scenario._native, controller, int(seed), native_model, report
            )
        self.scenario = scenario
        self.controller = controller
        self.seed = int(seed)
        warn_unreachable_goals(scenario, controller)

    def step(self, n: int = 1) -> None:
        """Advances ``n`` time steps of ``sim.dt`` (the GIL is released meanwhile).

        Steps beyond the scenario's duration are allowed: the simulation goes on.

        Parameters
        ----------
        n
            The number of steps, ≥ 0.

        Raises
        ------
        KeyboardInterrupt
            Ctrl-C, between two steps; the simulation is left at the last step finished.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n must be an int; got {type(n).__name__}")
        if n < 0:
            raise _fsapio.InvalidArgumentError(f"n must be >= 0; got {n}")
        if n > 2**63 - 1:  # the native count is 64-bit; no run could reach it anyway
            raise _fsapio.TooLargeError(f"n = {n} is beyond the limit of 2**63 - 1 steps")
        with self._lock:
            self._native.step(int(n))

    def set_accelerations(self, accelerations: ArrayLike, filter: bool = False) -> None:
        """Replaces the controller's output for the **next step only**.

        That step then applies the same limits as every step — ``a ← a·min(1, a_max/|a|)``,
        ``v ← clip(v + aΔt, v_max)`` — and does not call the controller (its random stream
        does not advance); the step after it uses the controller again. A second call before
        the step replaces the first. Call it before every [`step`][fsapio.Simulation.step] to
        drive the drones yourself.

        Parameters
        ----------
        accelerations
            (N, 3), m/s², finite.
        filter
            ``True`` passes the commands through the safety filter of docs/method.md §4b
            (``filter.*`` parameters, whatever ``filter.cbf`` says): a shield for your own
            controller or a learned policy. The default leaves them as given.

        Raises
        ------
        ValueError
            ``accelerations`` of the wrong shape or not finite, naming it.
        """
        a = as_float_array(accelerations, "accelerations")
        if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] != self.n_drones:
            shape = "(" + ", ".join(str(d) for d in a.shape) + ("," if a.ndim == 1 else "") + ")"
            raise _fsapio.InvalidArgumentError(
                f"accelerations has shape {shape}; expected ({self.n_drones}, 3)"
            )
        if not isinstance(filter, (bool, np.bool_)):
            raise TypeError(f"filter must be a bool; got {type(filter).__name__}")
        with self._lock:
            self._native.set_accelerations(a, bool(filter))

    @property
    def filter_active(self) -> NDArray[np.bool_]:
        """Per drone (N bools): whether the safety filter changed its command in the last
        filtered step; all False before the first one."""
        with self._lock:
            active = np.asarray(self._native.filter_active, dtype=bool)
        return active if active.size else np.zeros(self.n_drones, dtype=bool)

    def metrics(self) -> dict[str, float]:
        """The metrics of the steps taken so far (the initial state included), as
        [`fsapio.simulate`][fsapio.simulate] reports them for a whole run.

        Returns
        -------
        dict of float
            The metrics by name (docs/method.md §6).
        """
        with self._lock:
            return dict(self._native.metrics())

    @property
    def n_drones(self) -> int:
        """N."""
        return self.scenario.n_drones

    @property
    def time(self) -> float:
        """Simulation time, s (``step_index · dt``)."""
        with self._lock:
            return float(self._native.time)

    @property
    def step_index(self) -> int:
        """Steps taken."""
        with self._lock:
            return int(self._native.step_index)

    @property
    def total_steps(self) -> int:
        """Steps of the scenario's duration (what [`fsapio.simulate`][fsapio.simulate] runs)."""
        with self._lock:
            return int(self._native.total_steps)

    @property
    def positions(self) -> NDArray[np.float64]:
        """(N, 3) positions, m (a copy)."""
        with self._lock:
            return self._native.positions

    @property
    def velocities(self) -> NDArray[np.float64]:
        """(N, 3) velocities, m/s (a copy)."""
        with self._lock:
            return self._native.velocities

    @property
    def accelerations(self) -> NDArray[np.float64]:
        """(N, 3) accelerations the last step integrated, before the a_max clip
        (zeros before the first step; a copy)."""
        with self._lock:
            return self._native.accelerations

    @property
    def scores(self) -> NDArray[np.float64]:
        """(N,) safety scores of the current state in the frozen frame (a copy)."""
        with self._lock:
            return self._native.scores

    @property
    def zones(self) -> NDArray[np.int8]:
        """(N,) zone codes of the current state: 0 safe, 1 alert, 2 high-risk (a copy)."""
        with self._lock:
            return self._native.zones

    @property
    def indicators(self) -> NDArray[np.float64]:
        """(N, M) indicator rows of the current state (a copy)."""
        with self._lock:
            return self._native.indicators

    @property
    def safety_model(self) -> SafetyModel:
        """The frozen frame the scores are computed in."""
        with self._lock:
            return SafetyModel(self._native.safety_model)

    def controller_command(self) -> NDArray[np.float64]:
        """(N, 3) the controller's command for the current state, m/s² (before the a_max
        clip and unfiltered), computed as the next [`step`][fsapio.Simulation.step] would; the
        controller's random stream advances as that step would advance it. To fly a correction on
        top of it: ``sim.set_accelerations(sim.controller_command() + correction)`` — with a zero
        correction the step is the controller's own (for a controller that is not filtered).

        Returns
        -------
        numpy.ndarray
            (N, 3), m/s².
        """
        with self._lock:
            return self._native.controller_command()

    def get_state(self) -> str:
        """The state every future step depends on, as JSON text: positions, velocities,
        the last accelerations, the step index, the controller's random stream, the
        commands set for the next step, the body radii and the safety filter's flags
        and counters. [`set_state`][fsapio.Simulation.set_state] on a simulation of the same
        scenario, controller and frame then steps bit for bit as this one. The run metrics
        accumulated so far are not part of it (a restored simulation's
        [`metrics`][fsapio.Simulation.metrics] count from the restored state on).

        Returns
        -------
        str
            JSON text.
        """
        with self._lock:
            return self._native.get_state()

    def set_state(self, state: str) -> None:
        """Puts the simulation in ``state``.

        Parameters
        ----------
        state
            JSON text from [`get_state`][fsapio.Simulation.get_state] of a simulation of the
            same scenario, controller and frame.

        Raises
        ------
        ValueError
            A malformed or inconsistent state, naming the field; the simulation is unchanged.
        """
        if not isinstance(state, str):
            raise TypeError(f"state must be the str of get_state(); got {type(state).__name__}")
        with self._lock:
            self._native.set_state(state)

    def copy(self) -> Simulation:
        """An independent copy of the whole simulation (metrics included).

        Returns
        -------
        Simulation
            The copy.
        """
        clone = Simulation.__new__(Simulation)
        clone._lock = threading.RLock()
        with self._lock:
            clone._native = self._native.copy()
        clone.scenario = self.scenario
        clone.controller = self.controller
        clone.seed = self.seed
        return clone

    def __copy__(self) -> Simulation:
        return self.copy()

    def __deepcopy__(self, memo: dict[int, object]) -> Simulation:
        return self.copy()

    def __getstate__(self) -> dict[str, object]:
        # Pickled as scenario file text, frame JSON and state JSON: all exact for floats.
        return {
            "scenario": self.scenario.to_toml(),
            "controller": self.controller,
            "seed": self.seed,
            "safety_model": self.safety_model.to_json(),
            "state": self.get_state(),
        }

    def __setstate__(self, data: dict[str, object]) -> None:
        scenario = loads_scenario(str(data["scenario"]), "<pickled Simulation>")
        model = SafetyModel.from_json(str(data["safety_model"]))
        seed = data["seed"]
        assert isinstance(seed, int)
        Simulation.__init__(self, scenario, str(data["controller"]), seed, model)
        self.set_state(str(data["state"]))

    def __repr__(self) -> str:
        return (
            f"Simulation(scenario={self.scenario.name!r}, controller={self.controller!r}, "
            f"seed={self.seed}, step={self.step_index}, time={self.time:g})"
        )
