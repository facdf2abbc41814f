"""The limits of user-given sizes and seeds, checked before anything is allocated: the
one home of ``MAX_SEED`` in Python (the CLI, the array helpers and every entry point
import it from here; its value comes from the native core's ``limits::MAX_SEED``).

Seeds are unsigned 64-bit integers in the native core: every entry point takes
``0 <= seed <= 2**64 - 1`` and refuses anything else with a ``ValueError`` naming the
argument and the range (rather than the binding's ``OverflowError: int too big to
convert``, which names nothing). Counts that size native memory (drones, obstacles,
optimiser iterations and population) have the limits of [`SIZE_LIMITS`][fsapio.SIZE_LIMITS],
enforced by the native core with a [`fsapio.TooLargeError`][fsapio.TooLargeError] naming the
argument.
"""

from __future__ import annotations

import numpy as np

from fsapio import _fsapio

#: The largest seed (the native core's seeds are ``u64``): 2**64 - 1.
MAX_SEED: int = int(_fsapio.MAX_SEED)

SIZE_LIMITS: dict[str, int] = dict(_fsapio.SIZE_LIMITS)
"""The largest counts the native core builds or runs, checked before anything is
allocated (a [`fsapio.TooLargeError`][fsapio.TooLargeError] naming the argument beyond them):
``drones`` (1 000 000) and ``obstacles`` (1 000 000) of a built-in scenario, optimiser
``iterations`` per phase (10 000 000: one history entry each) and ``population``
(1 000 000), ``swarm_floats`` = population × len(x0) (100 000 000, 800 MB), and
``neighbor_entries`` = Σᵢ |Nᵢ|, the drone–neighbour pairs of one snapshot (50 000 000,
about 1.8 GB of neighbour lists: 20 000 drones within R of one another would need
4·10⁸), checked by [`fsapio.indicators`][fsapio.indicators], [`fsapio.evaluate`][fsapio.evaluate]
and every simulation step before the lists are built — ``max_neighbors`` / ``safety.max_neighbors``
= k keeps any swarm under it (at most N·k pairs); ``steps`` = round(sim.duration / sim.dt) of one
flight (10 000 000, checked in floating point wherever a scenario is built or loaded: a tiny
``sim.dt`` is refused naming it) and ``calibration_drone_steps`` = N · steps of one calibration
flight (100 000 000: the danger labels keep about 2 bytes each; refused before anything flies,
naming ``sim.duration``; pass a frame instead). A recording is limited by its byte budget
(``max_recording_bytes``) instead, and memory the system refuses for it is a ``MemoryError``."""

#: The largest sweep (grid points × controllers × seeds) [`fsapio.sweep`][fsapio.sweep] expands.
#: Every run becomes a task and a row held in memory (about 2 kB each with its
#: identity and values), so ten million runs take some 20 GB before the first flight;
#: beyond this a sweep is refused while its file is read, before any list is built.
MAX_SWEEP_RUNS: int = 1_000_000

#: The most Monte-Carlo runs one [`fsapio.compare`][fsapio.compare] (runs × controllers) or
#: [`fsapio.assess_frame`][fsapio.assess_frame] (runs) flies. Each run holds its scenario and a row
#: of metrics in memory (about 4 kB), and the bootstrap interval of each metric over n runs costs
#: about 10⁴·n operations plus BCa's jackknife, n² (42 s for one metric at n = 10⁵): beyond this a
#: call is refused, naming ``runs``, before anything is built. Larger studies are several calls with
#: consecutive seeds (or a sweep).
MAX_COMPARE_RUNS: int = 100_000


def check_seed(value: object, name: str = "seed") -> int:
    """``value`` as a seed: an ``int`` (not a bool) in ``[0, 2**64 - 1]``; else
    ``TypeError`` / ``ValueError`` naming ``name`` and the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int in [0, 2**64 - 1]; got {type(value).__name__}")
    if not 0 <= value <= MAX_SEED:
        raise _fsapio.InvalidArgumentError(
            f"{name} must be in [0, 2**64 - 1 = {MAX_SEED}]; got {value}"
        )
    return int(value)


def check_runs(runs: object, controllers: int = 1, name: str = "runs") -> int:
    """``runs`` as a positive int with ``runs × controllers`` at most
    ``MAX_COMPARE_RUNS``; a ``ValueError`` naming ``name`` and the
    limit otherwise (checked before anything is built or flown)."""
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise _fsapio.InvalidArgumentError(f"{name} must be a positive int; got {runs!r}")
    if runs * controllers > MAX_COMPARE_RUNS:
        each = f" × {controllers} controllers = {runs * controllers}" if controllers > 1 else ""
        raise _fsapio.TooLargeError(
            f"{name} = {runs}{each} runs is beyond the limit of {MAX_COMPARE_RUNS} runs in "
            "one call (every run holds a scenario and a row of metrics in memory, and each "
            "metric's bootstrap grows with the runs); split it into calls with fewer runs "
            "and consecutive seeds"
        )
    return int(runs)
