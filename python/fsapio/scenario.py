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
from fsapio._fsapio import ConfigError, InvalidArgumentError
from fsapio._parameters import CHOICE_NAMES as CHOICE_NAMES
from fsapio._parameters import CHOICE_VALUES as CHOICE_VALUES
from fsapio._parameters import PARAMETER_NAMES as PARAMETER_NAMES
from fsapio._parameters import PARAMETERS as PARAMETERS
from fsapio._parameters import Parameter as Parameter
from fsapio._parameters import default_real
from fsapio._scenario_arguments import as_count, body_radii, cooperation_flags, parameter_pairs
from fsapio.formation import Formation as Formation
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
            own_radii = body_radii(radii, n, "radii").tolist()
        flags = [] if cooperative is None else cooperation_flags(cooperative, n)
        self._native = _fsapio.Scenario.build(
            name,
            p,
            as_float_array(velocities, "velocities"),
            groups,
            cylinder_tuples(obstacles),
            parameter_pairs(parameters),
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
            _fsapio.Scenario.paper(as_count(seed, "seed"), as_float(perturbation, "perturbation"))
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
                as_count(n, "n"),
                as_float(radius, "radius"),
                as_count(seed, "seed"),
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
                as_count(n, "n"), as_count(seed, "seed"), as_float(perturbation, "perturbation")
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
                as_count(n, "n"), as_count(n_obstacles, "n_obstacles"), as_count(seed, "seed")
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
                as_count(n, "n"),
                as_float(gap, "gap"),
                as_count(seed, "seed"),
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
        try:
            text = Path(path).read_text(encoding="utf-8")
        except UnicodeDecodeError as error:
            raise ConfigError(str(path), None, f"not UTF-8 text ({error.reason})") from None
        except OSError as error:
            raise ConfigError(str(path), None, error.strerror or str(error)) from None
        return cls._wrap(_fsapio.scenario_from_toml(text, str(path)))

    def to_toml(self) -> str:
        """The scenario as a scenario file
        ([`fsapio.scenario_file.dumps_scenario`][fsapio.scenario_file.dumps_scenario]).

        Returns
        -------
        str
            The TOML text.
        """
        return _fsapio.scenario_to_toml(self._native)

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
        return Scenario._wrap(self._native.with_parameters(parameter_pairs(parameters)))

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
                parameter_pairs(parameters),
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
