"""The optimisers' look-ahead cost and one PIO refinement of a drone's direction, on one
snapshot of a swarm (docs/method.md §4), outside any simulation.

[`lookahead_cost`][fsapio.lookahead_cost] is the cost ``f_i(a)`` the optimiser-based controllers
minimise; [`optimise_direction`][fsapio.optimise_direction] is the refinement they apply to a
triggered drone, the very Rust function the simulator calls
(``fsapio_core::optimised::optimise_direction``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array, as_int, as_seed
from fsapio._fsapio import InvalidArgumentError
from fsapio._parameters import default_real
from fsapio.obstacles import Cylinder, cylinder_tuples
from fsapio.optimizers import PIO_VARIANTS, require_variant
from fsapio.safety import SafetyModel


@dataclass(frozen=True, eq=False)
class Refinement:
    """What [`optimise_direction`][fsapio.optimise_direction] returns.

    Parameters
    ----------
    acceleration
        (3,) the fused command: ``|a| u_best`` if ``best_cost < apf_cost``, else ``a`` (not clipped
        to ``a_max``; the simulator clips every command).
    u_best
        (3,) the best unit direction evaluated (zeros when ``a = 0``: nothing to search).
    best_cost
        ``f_i(|a| u_best)``.
    apf_cost
        ``f_i(a)``, the cost of the APF command itself.
    nfev
        Cost evaluations made by PIO: at most 2 269 (improved) or 2 116 (canonical), fewer when the
        flock converges or its best stops moving (the controllers' stops: tolerance 1e-3, stall
        window 10 iterations); 0 when ``a = 0``. The evaluation of ``apf_cost`` is not counted.
    """

    acceleration: NDArray[np.float64]
    u_best: NDArray[np.float64]
    best_cost: float
    apf_cost: float
    nfev: int

    @property
    def improved(self) -> bool:
        """True when PIO's direction replaced the APF command."""
        return self.best_cost < self.apf_cost

    def __repr__(self) -> str:
        return (
            f"Refinement(acceleration={self.acceleration!r}, best_cost={self.best_cost!r}, "
            f"apf_cost={self.apf_cost!r}, nfev={self.nfev})"
        )


def lookahead_cost(
    positions: ArrayLike,
    velocities: ArrayLike,
    index: int,
    acceleration: ArrayLike,
    safety_model: SafetyModel,
    *,
    perception_radius: float = default_real("safety.perception_radius"),
    tau: float = default_real("safety.tau"),
    k_r: float = default_real("safety.k_r"),
    d0: float = default_real("safety.d0"),
    horizon: float = default_real("optimiser.horizon"),
    v_max: float = default_real("sim.v_max"),
    a_max: float = default_real("sim.a_max"),
    obstacles: Sequence[Cylinder] = (),
) -> float:
    """The look-ahead cost ``f_i(a)``: drone ``index``'s score in ``safety_model`` at the state
    it reaches by applying ``acceleration`` for ``horizon`` seconds.

    ``a ← a·min(1, a_max/|a|)``, ``v' = clip(v + a·H, v_max)``, ``p' = p + ½(v + v')·H``;
    every neighbour (within ``perception_radius`` now) moves at constant velocity,
    ``p_j' = p_j + v_j·H``; the indicator row of the drone is computed over that predicted
    neighbourhood (those within R of p'), plus the two obstacle columns at p' when
    ``obstacles`` are given, and scored in the frozen frame (clipped to [0, 1]). At
    ``horizon = 0`` it is the drone's current score. The GIL is released during the
    computation. The defaults are the scenario parameters named.

    Parameters
    ----------
    positions
        (N, 3), m, finite: the snapshot.
    velocities
        (N, 3), m/s, finite.
    index
        The drone whose command is scored, 0 ≤ index < N.
    acceleration
        (3,), m/s²: the command (for [`optimise_direction`][fsapio.optimise_direction], the
        APF command to refine).
    safety_model
        The frozen frame, with the columns of the scenario's indicator rows
        (``Scenario.indicator_names``: 8 or 10 with the paper's columns, 9 or 12 with the
        closest-approach columns of ``safety.columns``).
    perception_radius
        R, m: the neighbourhood (``safety.perception_radius``).
    tau
        τ, the exponent of the local potential energy (``safety.tau``).
    k_r
        The repulsion coefficient k_r of the indicators (``safety.k_r``).
    d0
        The repulsion range d0 of the indicators, m (``safety.d0``).
    horizon
        H, s: how far ahead the state is predicted (``optimiser.horizon``).
    v_max
        The speed limit, m/s (``sim.v_max``).
    a_max
        The acceleration limit, m/s² (``sim.a_max``).
    obstacles
        The cylinders of the two obstacle columns (none: 8 columns).

    Returns
    -------
    float
        The score in [0, 1].

    Raises
    ------
    ValueError
        Arrays of the wrong shape or not finite, ``index`` out of range, or a frame of the
        wrong width; each names the argument.
    """
    args = _common(positions, velocities, index, acceleration, safety_model)
    return _fsapio.lookahead_cost(
        *args,
        **_keywords(perception_radius, tau, k_r, d0, horizon, v_max, a_max, obstacles),
    )


def optimise_direction(
    positions: ArrayLike,
    velocities: ArrayLike,
    index: int,
    acceleration: ArrayLike,
    safety_model: SafetyModel,
    *,
    perception_radius: float = default_real("safety.perception_radius"),
    tau: float = default_real("safety.tau"),
    k_r: float = default_real("safety.k_r"),
    d0: float = default_real("safety.d0"),
    horizon: float = default_real("optimiser.horizon"),
    v_max: float = default_real("sim.v_max"),
    a_max: float = default_real("sim.a_max"),
    variant: str = PIO_VARIANTS[0],
    seed: int = 0,
    obstacles: Sequence[Cylinder] = (),
) -> Refinement:
    """One PIO refinement of drone ``index``'s direction, exactly as the optimiser-based
    controllers refine a triggered drone's APF command ``acceleration``.

    PIO (the paper's population 20, at most 100 map-and-compass iterations with r = 0.02 and
    80 landmark iterations, the repaired operators, stopping once the flock has collapsed to
    within 1e-3 or its best direction has moved less than that in 10 iterations) searches
    the unit direction u, starting from ``acceleration/|acceleration|`` and seeded by
    ``seed``, minimising ``f(u) = lookahead_cost(|acceleration|·u)`` (see
    [`lookahead_cost`][fsapio.lookahead_cost] for the cost). Fusion: the result's
    ``acceleration`` is ``|acceleration|·u_best`` if that lowers the cost below the APF
    command's, else ``acceleration`` unchanged. A zero ``acceleration`` has no direction to
    refine: PIO does not run (``nfev = 0``). The same seed gives the same result; the GIL is
    released during the run.

    Parameters
    ----------
    positions
        (N, 3), m, finite: the snapshot.
    velocities
        (N, 3), m/s, finite.
    index
        The drone whose command is scored, 0 ≤ index < N.
    acceleration
        (3,), m/s²: the command (for [`optimise_direction`][fsapio.optimise_direction], the
        APF command to refine).
    safety_model
        The frozen frame, with the columns of the scenario's indicator rows
        (``Scenario.indicator_names``: 8 or 10 with the paper's columns, 9 or 12 with the
        closest-approach columns of ``safety.columns``).
    perception_radius
        R, m: the neighbourhood (``safety.perception_radius``).
    tau
        τ, the exponent of the local potential energy (``safety.tau``).
    k_r
        The repulsion coefficient k_r of the indicators (``safety.k_r``).
    d0
        The repulsion range d0 of the indicators, m (``safety.d0``).
    horizon
        H, s: how far ahead the state is predicted (``optimiser.horizon``).
    v_max
        The speed limit, m/s (``sim.v_max``).
    a_max
        The acceleration limit, m/s² (``sim.a_max``).
    variant
        ``"improved"`` as in ``fsa-pio``, or ``"canonical"`` as in ``pio``
        ([`PIO_VARIANTS`][fsapio.PIO_VARIANTS]).
    seed
        Seeds PIO's random numbers.
    obstacles
        The cylinders of the two obstacle columns (none: 8 columns).

    Returns
    -------
    Refinement
        The fused command, the best direction and the costs.

    Raises
    ------
    ValueError
        As for [`lookahead_cost`][fsapio.lookahead_cost], or an unknown ``variant``.
    """
    require_variant(variant)
    args = _common(positions, velocities, index, acceleration, safety_model)
    fused, u_best, best_cost, apf_cost, nfev = _fsapio.optimise_direction(
        *args,
        **_keywords(perception_radius, tau, k_r, d0, horizon, v_max, a_max, obstacles),
        variant=variant,
        seed=as_seed(seed),
    )
    return Refinement(
        acceleration=fused, u_best=u_best, best_cost=best_cost, apf_cost=apf_cost, nfev=nfev
    )


class _Keywords(TypedDict):
    """The keyword arguments both native calls take."""

    perception_radius: float
    tau: float
    k_r: float
    d0: float
    horizon: float
    v_max: float
    a_max: float
    obstacles: list[tuple[float, float, float, float]]


def _common(
    positions: ArrayLike,
    velocities: ArrayLike,
    index: object,
    acceleration: ArrayLike,
    safety_model: object,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int, NDArray[np.float64], _fsapio.SafetyModel]:
    if not isinstance(safety_model, SafetyModel):
        raise TypeError(
            f"safety_model must be a fsapio.SafetyModel; got {type(safety_model).__name__}"
        )
    drone = as_int(index, "index")
    if drone < 0:
        raise InvalidArgumentError(f"index must be a non-negative drone index; got {drone}")
    return (
        as_float_array(positions, "positions"),
        as_float_array(velocities, "velocities"),
        drone,
        as_float_array(acceleration, "acceleration"),
        safety_model._native,
    )


def _keywords(
    perception_radius: float,
    tau: float,
    k_r: float,
    d0: float,
    horizon: float,
    v_max: float,
    a_max: float,
    obstacles: Sequence[Cylinder],
) -> _Keywords:
    return {
        "perception_radius": as_float(perception_radius, "perception_radius"),
        "tau": as_float(tau, "tau"),
        "k_r": as_float(k_r, "k_r"),
        "d0": as_float(d0, "d0"),
        "horizon": as_float(horizon, "horizon"),
        "v_max": as_float(v_max, "v_max"),
        "a_max": as_float(a_max, "a_max"),
        "obstacles": cylinder_tuples(obstacles),
    }
