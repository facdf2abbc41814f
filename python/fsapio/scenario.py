"""Scenarios: drones, routes, cylinders and every parameter of a run (docs/method.md §6).

The built-in geometries are documented in ``fsapio-core``'s ``scenario/builtin.rs`` and in the
README. All lengths are metres, speeds m/s, times s. Parameters are named by dotted
names ([`PARAMETER_NAMES`][fsapio.PARAMETER_NAMES]: ``"sim.dt"``, ``"apf.k_r"``,
``"safety.theta2"``, …; kinds, defaults, units and ranges in [`PARAMETERS`][fsapio.PARAMETERS]); the
named choices ([`CHOICE_NAMES`][fsapio.CHOICE_NAMES], e.g. ``"apf.field"``) take a str, one of
[`CHOICE_VALUES`][fsapio.CHOICE_VALUES], wherever a parameter is accepted.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array
from fsapio._fsapio import COORDINATE_LIMIT, ConfigError, InvalidArgumentError
from fsapio._limits import MAX_SEED
from fsapio._parameters import CHOICE_NAMES as CHOICE_NAMES
from fsapio._parameters import CHOICE_VALUES as CHOICE_VALUES
from fsapio._parameters import PARAMETER_NAMES as PARAMETER_NAMES
from fsapio._parameters import PARAMETERS as PARAMETERS
from fsapio._parameters import Parameter as Parameter
from fsapio._parameters import default_real
from fsapio.obstacles import Cylinder, cylinder_tuples

SCENARIO_NAMES: tuple[str, ...] = ("paper", "antipodal", "crossing", "forest", "corridor")
"""The built-in scenarios, by [`Scenario.named`][fsapio.Scenario.named] name."""

#: The [`Scenario.named`][fsapio.Scenario.named] options that turn a built-in scenario's random
#: perturbation off: its nominal geometry, on which [`fsapio.compare`][fsapio.compare] and the
#: sweeps fit a frozen safety frame. The forest has none (its cylinders are the
#: geometry).
NOMINAL_OPTIONS: dict[str, dict[str, float]] = {
    "paper": {"perturbation": 0.0},
    "crossing": {"perturbation": 0.0},
    "corridor": {"perturbation": 0.0},
    "antipodal": {"noise": 0.0},
}


def _as_count(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int; got {type(value).__name__}")
    if value < 0:
        raise InvalidArgumentError(f"{name} must be >= 0; got {value}")
    if value > MAX_SEED:  # a u64 (seed) or usize (count) in the native core
        raise InvalidArgumentError(f"{name} must be <= 2**64 - 1 = {MAX_SEED}; got {value}")
    return int(value)


def _vector3(value: ArrayLike, name: str) -> list[float]:
    array = as_float_array(value, name)
    if array.shape != (3,):
        raise InvalidArgumentError(f"{name} has shape {array.shape}; expected (3,)")
    return array.tolist()


def _radii(value: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``value`` as ``n`` body radii (m): finite, > 0 and at most 1e9; the error names
    ``name`` and the first bad entry (``radii[3]``)."""
    radii = as_float_array(value, name)
    if radii.shape != (n,):
        raise InvalidArgumentError(
            f"{name} has shape {radii.shape}; expected ({n},), one per drone"
        )
    bad = ~(np.isfinite(radii) & (radii > 0) & (radii <= COORDINATE_LIMIT))
    if bad.any():
        k = int(np.argmax(bad))
        raise InvalidArgumentError(
            f"{name}[{k}] must be a body radius: finite, > 0 and at most 1e9 m; got {radii[k]}"
        )
    return radii


def _parameter_pairs(parameters: Mapping[str, Any] | None) -> list[tuple[str, float | str]]:
    """(name, value) pairs for the native layer: a str value goes to the named choice
    of that name (the core names the parameter and lists the values if it is not one),
    anything else must be a number (a flag may be a bool; a count that allows none,
    None for 0)."""
    pairs: list[tuple[str, float | str]] = []
    for key, value in (parameters or {}).items():
        if not isinstance(key, str):
            raise TypeError(f"parameter names must be str; got {key!r}")
        if isinstance(value, (str, np.str_)):
            pairs.append((key, str(value)))
            continue
        parameter = PARAMETERS.get(key)
        kind = parameter.kind if parameter is not None else None
        if kind == "choice":
            values = ", ".join(CHOICE_VALUES[key])
            raise TypeError(f"{key} is a named choice: give a str, one of {values}; got {value!r}")
        if parameter is not None and parameter.none is not None and value is None:
            value = 0
        if kind == "flag" and isinstance(value, (bool, np.bool_)):
            value = float(value)
        pairs.append((key, as_float(value, key)))
    return pairs


def _cooperative(value: ArrayLike, n: int) -> list[bool]:
    """``value`` as ``n`` cooperation flags (bools, or 0/1); the error names
    ``cooperative`` and the first bad entry."""
    flags = np.asarray(value)
    if flags.shape != (n,):
        raise ValueError(f"cooperative has shape {flags.shape}; expected ({n},), one per drone")
    if flags.dtype != np.bool_:
        if not np.issubdtype(flags.dtype, np.number) or not np.isin(flags, (0, 1)).all():
            bad = next(
                k for k, f in enumerate(flags.tolist()) if isinstance(f, str) or f not in (0, 1)
            )
            raise ValueError(
                f"cooperative[{bad}] must be a bool (True: the drone cooperates); "
                f"got {flags[bad]!r}"
            )
    return [bool(f) for f in flags.tolist()]


class Formation:
    """A group flying in formation behind a virtual leader.

    The leader flies from ``start`` to ``goal`` at ``cruise_speed`` and stops; member k's
    target is ``leader + Rot_z(heading) slots[k]``.

    Parameters
    ----------
    slots
        (K, 3), m, in the leader's frame (x forward, y left, z up).
    start
        (3,), m: the leader's start.
    goal
        (3,), m: the leader's goal.
    cruise_speed
        The leader's speed, m/s (``guidance.cruise_speed``).
    radii
        (K,), m: the members' body radii (None: each has ``metrics.body_radius``).
    """

    __slots__ = ("cruise_speed", "goal", "radii", "slots", "start")

    def __init__(
        self,
        slots: ArrayLike,
        start: ArrayLike,
        goal: ArrayLike,
        cruise_speed: float = default_real("guidance.cruise_speed"),
        radii: ArrayLike | None = None,
    ) -> None:
        self.slots = as_float_array(slots, "slots")
        if self.slots.ndim != 2 or self.slots.shape[1] != 3 or len(self.slots) == 0:
            raise InvalidArgumentError(
                f"slots has shape {self.slots.shape}; expected (K, 3) with K >= 1"
            )
        self.start = np.array(_vector3(start, "start"))
        self.goal = np.array(_vector3(goal, "goal"))
        self.cruise_speed = as_float(cruise_speed, "cruise_speed")
        self.radii = None if radii is None else _radii(radii, len(self.slots), "radii")
        if self.radii is not None:
            overlap = _fsapio.first_overlap(self.slots, self.radii)
            if overlap is not None:
                i, j, distance, contact = overlap
                raise InvalidArgumentError(
                    f"slots: member {j} sits {distance:g} m from member {i}, closer than "
                    f"their body radii radii[{i}] + radii[{j}] ({contact:g} m)"
                )

    def initial_positions(self) -> NDArray[np.float64]:
        """(K, 3) slot positions at t = 0.

        Returns
        -------
        numpy.ndarray
            (K, 3), m.
        """
        route = self.goal - self.start
        heading = np.arctan2(route[1], route[0]) if np.hypot(route[0], route[1]) > 0 else 0.0
        c, s = np.cos(heading), np.sin(heading)
        rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return self.start + self.slots @ rotation.T

    def initial_velocities(self) -> NDArray[np.float64]:
        """(K, 3): every member flying along the route at cruise speed.

        Returns
        -------
        numpy.ndarray
            (K, 3), m/s.
        """
        route = self.goal - self.start
        length = np.linalg.norm(route)
        direction = route / length if length > 0 else np.zeros(3)
        return np.tile(direction * self.cruise_speed, (len(self.slots), 1))


class Scenario:
    """A scenario: drones, their targets, obstacles and parameters.

    Build one with a named constructor ([`paper`][fsapio.Scenario.paper],
    [`antipodal`][fsapio.Scenario.antipodal], [`crossing`][fsapio.Scenario.crossing],
    [`forest`][fsapio.Scenario.forest], [`corridor`][fsapio.Scenario.corridor]) or from
    arrays::

        Scenario(positions, velocities, goals=goals, obstacles=[Cylinder(...)])
        Scenario(formations=[Formation(slots, start, goal)], parameters={"apf.k_r": 20})

    Parameters
    ----------
    positions
        (N, 3) start positions, m. With ``formations``: default the slots at t = 0.
    velocities
        (N, 3) start velocities, m/s. With ``formations``: default the slots' flying at
        cruise speed.
    goals
        (N, 3), m: each drone has its own target, which moves from the drone's start to its
        goal at ``cruise_speed``.
    formations
        The drones are the formations' members in order (instead of ``goals``).
    obstacles
        The cylinders.
    cruise_speed
        m/s, the targets' speed (``guidance.cruise_speed``).
    parameters
        Dotted names to values ([`PARAMETER_NAMES`][fsapio.PARAMETER_NAMES], numbers;
        [`CHOICE_NAMES`][fsapio.CHOICE_NAMES], str such as ``{"apf.field": "paper"}``);
        everything not given keeps its default.
    name
        The scenario's name (in titles, results and files).
    radii
        (N,), m: the drones' body radii (default ``metrics.body_radius`` each; or per
        formation, [`Formation`][fsapio.Formation] ``radii``): a pair collides closer than
        r_i + r_j, a drone and a cylinder at a clearance below r_i, and the safety filter
        keeps r_i + r_j + ``filter.margin``.
    cooperative
        (N,) bools: whether each drone cooperates (default: all do); a non-cooperative drone
        flies its route (attraction and damping toward its target), avoids no one and is
        never filtered, and the others take the whole responsibility for it
        (docs/method.md §7).

    Raises
    ------
    ValueError
        Arrays of inconsistent shapes, non-finite values, an unknown parameter or a value
        out of its range; each names the argument.

    Examples
    --------
    >>> import numpy as np, fsapio
    >>> start = np.array([[0.0, 0.0, 50.0], [100.0, 0.0, 50.0]])
    >>> scenario = fsapio.Scenario(start, np.zeros((2, 3)), goals=start[::-1].copy(),
    ...                            parameters={"sim.duration": 20.0})
    >>> scenario.n_drones, scenario.parameters()["sim.duration"]
    (2, 20.0)
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        positions: ArrayLike | None = None,
        velocities: ArrayLike | None = None,
        *,
        goals: ArrayLike | None = None,
        formations: Sequence[Formation] | None = None,
        obstacles: Sequence[Cylinder] = (),
        cruise_speed: float = default_real("guidance.cruise_speed"),
        parameters: Mapping[str, Any] | None = None,
        name: str = "custom",
        radii: ArrayLike | None = None,
        cooperative: ArrayLike | None = None,
    ) -> None:
        if (goals is None) == (formations is None):
            raise InvalidArgumentError("give exactly one of goals (one per drone) or formations")
        groups = []
        own_radii: list[float | None] = []
        if formations is not None:
            if isinstance(formations, Formation) or not isinstance(formations, Sequence):
                raise TypeError(
                    "formations must be a sequence of fsapio.Formation; got "
                    f"{type(formations).__name__}"
                )
            if len(formations) == 0:
                raise InvalidArgumentError(
                    "formations is empty; give at least one fsapio.Formation"
                )
            first = 0
            member_radii: list[float | None] = []
            for k, formation in enumerate(formations):
                if not isinstance(formation, Formation):
                    raise TypeError(f"formations[{k}] must be a fsapio.Formation")
                count = len(formation.slots)
                groups.append(
                    (
                        formation.start.tolist(),
                        formation.goal.tolist(),
                        formation.cruise_speed,
                        list(range(first, first + count)),
                        formation.slots.tolist(),
                    )
                )
                first += count
                member_radii.extend(
                    [None] * count if formation.radii is None else formation.radii.tolist()
                )
            if any(r is not None for r in member_radii):
                if radii is not None:
                    raise InvalidArgumentError(
                        "give the body radii either as radii or as the formations' radii, not both"
                    )
                own_radii = member_radii
            if positions is None:
                positions = np.concatenate([f.initial_positions() for f in formations])
            if velocities is None:
                velocities = np.concatenate([f.initial_velocities() for f in formations])
        else:
            if positions is None or goals is None:  # goals: given, checked above
                raise InvalidArgumentError("positions are required with goals")
            p = as_float_array(positions, "positions")
            g = as_float_array(goals, "goals")
            if p.ndim != 2 or p.shape[1] != 3:
                raise _fsapio.ShapeError(f"positions has shape {p.shape}; expected (N, 3)")
            if g.shape != p.shape:
                raise InvalidArgumentError(
                    f"goals has shape {g.shape}; expected {p.shape} to match positions"
                )
            speed = as_float(cruise_speed, "cruise_speed")
            groups = [
                (start.tolist(), goal.tolist(), speed, [i], [[0.0, 0.0, 0.0]])
                for i, (start, goal) in enumerate(zip(p, g, strict=True))
            ]
            if velocities is None:
                velocities = np.zeros_like(p)
        if not isinstance(name, str):
            raise TypeError(f"name must be a str; got {type(name).__name__}")
        p = as_float_array(positions, "positions")
        n = p.shape[0] if p.ndim >= 1 else 0
        if radii is not None:
            own_radii = _radii(radii, n, "radii").tolist()
        flags = [] if cooperative is None else _cooperative(cooperative, n)
        self._native = _fsapio.Scenario.build(
            name,
            p,
            as_float_array(velocities, "velocities"),
            groups,
            cylinder_tuples(obstacles),
            _parameter_pairs(parameters),
            own_radii,
            flags,
        )

    @classmethod
    def _wrap(cls, native: _fsapio.Scenario) -> Scenario:
        scenario = cls.__new__(cls)
        scenario._native = native
        return scenario

    @classmethod
    def paper(cls, seed: int = 0, perturbation: float = 1.0) -> Scenario:
        """The paper's scenario: a V formation of 5 through two gates and a splitting cylinder,
        with 3 drones of cross traffic (8 drones).

        Parameters
        ----------
        seed
            Seeds the Monte-Carlo shifts.
        perturbation
            Scales the Monte-Carlo shifts drawn from ``seed`` (0: the nominal geometry).

        Returns
        -------
        Scenario
            8 drones, named ``"paper"``.
        """
        return cls._wrap(
            _fsapio.Scenario.paper(_as_count(seed, "seed"), as_float(perturbation, "perturbation"))
        )

    @classmethod
    def antipodal(
        cls, n: int = 10, radius: float = 200.0, seed: int = 0, noise: float = 0.0
    ) -> Scenario:
        """``n`` drones on a circle swap to the opposite points.

        Parameters
        ----------
        n
            The number of drones.
        radius
            The circle's radius, m.
        seed
            Seeds the jitter.
        noise
            Starts jittered by up to ±0.5 m × ``noise`` (0: exactly symmetric).

        Returns
        -------
        Scenario
            Named ``"antipodal"``.
        """
        return cls._wrap(
            _fsapio.Scenario.antipodal(
                _as_count(n, "n"),
                as_float(radius, "radius"),
                _as_count(seed, "seed"),
                as_float(noise, "noise"),
            )
        )

    @classmethod
    def crossing(cls, n: int = 5, seed: int = 0, perturbation: float = 1.0) -> Scenario:
        """Two V formations of ``n`` drones meeting head-on.

        Parameters
        ----------
        n
            Drones per formation.
        seed
            Seeds the Monte-Carlo shifts.
        perturbation
            Scales them (0: the nominal geometry).

        Returns
        -------
        Scenario
            Named ``"crossing"``.
        """
        return cls._wrap(
            _fsapio.Scenario.crossing(
                _as_count(n, "n"), _as_count(seed, "seed"), as_float(perturbation, "perturbation")
            )
        )

    @classmethod
    def forest(cls, n: int = 10, n_obstacles: int = 40, seed: int = 0) -> Scenario:
        """``n`` drones abreast through ``n_obstacles`` random cylinders.

        Parameters
        ----------
        n
            The number of drones.
        n_obstacles
            The number of cylinders.
        seed
            Seeds the forest (the geometry is the seed).

        Returns
        -------
        Scenario
            Named ``"forest"``.
        """
        return cls._wrap(
            _fsapio.Scenario.forest(
                _as_count(n, "n"), _as_count(n_obstacles, "n_obstacles"), _as_count(seed, "seed")
            )
        )

    @classmethod
    def corridor(
        cls, n: int = 5, gap: float = 200.0, seed: int = 0, perturbation: float = 1.0
    ) -> Scenario:
        """A V formation of ``n`` through a corridor ``gap`` m wide.

        Parameters
        ----------
        n
            The number of drones.
        gap
            The corridor's width, m.
        seed
            Seeds the Monte-Carlo shifts.
        perturbation
            Scales them (0: the nominal geometry).

        Returns
        -------
        Scenario
            Named ``"corridor"``.
        """
        return cls._wrap(
            _fsapio.Scenario.corridor(
                _as_count(n, "n"),
                as_float(gap, "gap"),
                _as_count(seed, "seed"),
                as_float(perturbation, "perturbation"),
            )
        )

    @classmethod
    def named(cls, name: str, **options: Any) -> Scenario:
        """A built-in scenario by name, with its constructor's keyword options.

        Parameters
        ----------
        name
            One of [`SCENARIO_NAMES`][fsapio.SCENARIO_NAMES].
        **options
            The keyword options of its constructor, e.g. ``Scenario.named("antipodal", n=20)``.

        Returns
        -------
        Scenario
            The scenario.

        Raises
        ------
        ValueError
            An unknown name or option.

        Examples
        --------
        >>> import fsapio
        >>> fsapio.Scenario.named("antipodal", n=20).n_drones
        20
        """
        if not isinstance(name, str) or name not in SCENARIO_NAMES:
            raise InvalidArgumentError(
                f"unknown scenario {name!r}; the built-in scenarios are {', '.join(SCENARIO_NAMES)}"
            )
        return getattr(cls, name)(**options)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scenario:
        """Reads a scenario file (TOML;
        [`fsapio.scenario_file.load_scenario`][fsapio.scenario_file.load_scenario]).

        Parameters
        ----------
        path
            The file.

        Returns
        -------
        Scenario
            The scenario it describes.

        Raises
        ------
        ConfigError
            A file that cannot be read or decoded, or a problem in it, naming the key.
        """
        return load_scenario(path)

    def to_toml(self) -> str:
        """The scenario as a scenario file
        ([`fsapio.scenario_file.dumps_scenario`][fsapio.scenario_file.dumps_scenario]).

        Returns
        -------
        str
            The TOML text.
        """
        return dumps_scenario(self)

    def with_parameters(self, parameters: Mapping[str, Any]) -> Scenario:
        """A copy with the given parameters changed; validated.

        Parameters
        ----------
        parameters
            Dotted names ([`PARAMETER_NAMES`][fsapio.PARAMETER_NAMES],
            [`CHOICE_NAMES`][fsapio.CHOICE_NAMES]) to values.

        Returns
        -------
        Scenario
            The copy.

        Raises
        ------
        ValueError
            An unknown name or a value out of its range.
        """
        return Scenario._wrap(self._native.with_parameters(_parameter_pairs(parameters)))

    def parameters(self) -> dict[str, Any]:
        """Every parameter by dotted name ([`PARAMETER_NAMES`][fsapio.PARAMETER_NAMES]: a float; a
        flag such as ``filter.cbf`` a bool; a count whose 0 means none, ``safety.max_neighbors``, an
        int or None), then every named choice (a str).

        Returns
        -------
        dict
            Values by dotted name.
        """
        out: dict[str, Any] = dict(self._native.parameters())
        for name, value in out.items():
            parameter = PARAMETERS[name]
            if parameter.kind == "flag":
                out[name] = bool(value)
            elif parameter.none is not None:
                out[name] = int(value) if value > 0 else None
        out.update(self._native.choices())
        return out

    def to_dict(self) -> dict[str, Any]:
        """Everything that defines the scenario, as plain Python data (JSON-ready);
        [`from_dict`][fsapio.Scenario.from_dict] rebuilds it exactly. ``"radii"`` (one per drone,
        None for the default) is present only when some drone has a radius of its own,
        ``"cooperative"`` (one bool per drone) only when some drone does not cooperate.

        Returns
        -------
        dict
            JSON-ready data.
        """
        return (
            {
                "name": self.name,
                "positions": self.positions.tolist(),
                "velocities": self.velocities.tolist(),
                "groups": [
                    {
                        "start": list(s),
                        "goal": list(g),
                        "cruise_speed": c,
                        "members": list(m),
                        "slots": [list(x) for x in slots],
                    }
                    for s, g, c, m, slots in self._native.groups
                ],
                "obstacles": [list(c) for c in self._native.obstacles],
                "parameters": self.parameters(),
            }
            | ({"radii": own} if (own := self._native.own_radii) else {})
            | ({"cooperative": flags} if (flags := self._native.own_cooperative) else {})
        )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        """The scenario written by [`to_dict`][fsapio.Scenario.to_dict].

        Parameters
        ----------
        data
            The dictionary.

        Returns
        -------
        Scenario
            The scenario.
        """
        groups = [
            (
                list(g["start"]),
                list(g["goal"]),
                float(g["cruise_speed"]),
                list(g["members"]),
                [list(x) for x in g["slots"]],
            )
            for g in data["groups"]
        ]
        parameters = {k: v for k, v in data["parameters"].items() if k != "guidance.cruise_speed"}
        return cls._wrap(
            _fsapio.Scenario.build(
                str(data["name"]),
                as_float_array(np.reshape(data["positions"], (-1, 3)), "positions"),
                as_float_array(np.reshape(data["velocities"], (-1, 3)), "velocities"),
                groups,
                [tuple(c) for c in data["obstacles"]],
                _parameter_pairs(parameters),
                [None if r is None else float(r) for r in data.get("radii", [])],
                [bool(c) for c in data.get("cooperative", [])],
            )
        )

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self._native.name

    @property
    def indicator_names(self) -> tuple[str, ...]:
        """The columns of the scenario's indicator rows, in order (docs/method.md §1):
        [`INDICATOR_NAMES`][fsapio.INDICATOR_NAMES], the two obstacle columns when it has obstacles,
        then the closest-approach columns of ``safety.columns`` — what a frame scoring it must have
        been fitted on ([`SafetyModel.feature_names`][fsapio.SafetyModel.feature_names])."""
        return tuple(self._native.indicator_names)

    @property
    def n_drones(self) -> int:
        """Number of drones N."""
        return self._native.n_drones

    @property
    def positions(self) -> NDArray[np.float64]:
        """(N, 3) initial positions, m."""
        return self._native.positions

    @property
    def velocities(self) -> NDArray[np.float64]:
        """(N, 3) initial velocities, m/s."""
        return self._native.velocities

    @property
    def radii(self) -> NDArray[np.float64]:
        """(N,) body radii, m: each drone's own, or ``metrics.body_radius``."""
        return self._native.radii

    @property
    def cooperative(self) -> NDArray[np.bool_]:
        """(N,) whether each drone cooperates (docs/method.md §7)."""
        return self._native.cooperative

    @property
    def goals(self) -> NDArray[np.float64]:
        """(N, 3) final targets (slots once every leader has arrived), m."""
        return self._native.goals

    @property
    def obstacles(self) -> list[Cylinder]:
        """The cylinders."""
        return [Cylinder(*c) for c in self._native.obstacles]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"Scenario({self.name!r}, n_drones={self.n_drones}, "
            f"obstacles={len(self._native.obstacles)})"
        )


# ------------------------------------------------------------------ scenario files
def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """The scenario described by the TOML ``text``.

    Parameters
    ----------
    text
        A scenario file's text.
    source
        Names it in errors.

    Returns
    -------
    Scenario
        The scenario.

    Raises
    ------
    ConfigError
        A problem in the text, naming ``source`` and the key.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str; got {type(text).__name__}")
    return Scenario._wrap(_fsapio.scenario_from_toml(text, str(source)))


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Reads a scenario file.

    Parameters
    ----------
    path
        The TOML file.

    Returns
    -------
    Scenario
        The scenario it describes.

    Raises
    ------
    ConfigError
        A problem in the file, or a file that cannot be read or decoded (UTF-8).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(str(path), None, f"not UTF-8 text ({error.reason})") from None
    except OSError as error:
        raise ConfigError(str(path), None, error.strerror or str(error)) from None
    return loads_scenario(text, str(path))


def dumps_scenario(scenario: Scenario) -> str:
    """``scenario`` as a scenario file (TOML): every parameter with its unit as a comment,
    every drone, group and cylinder.

    Parameters
    ----------
    scenario
        The scenario.

    Returns
    -------
    str
        The TOML text ([`load_scenario`][fsapio.scenario_file.load_scenario] reads it back).

    Examples
    --------
    >>> import fsapio
    >>> from fsapio.scenario_file import dumps_scenario, loads_scenario
    >>> scenario = fsapio.Scenario.named("paper")
    >>> loads_scenario(dumps_scenario(scenario)) == scenario
    True
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    return _fsapio.scenario_to_toml(scenario._native)
