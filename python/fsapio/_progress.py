"""Progress bars for long work: a tqdm bar on a terminal, nothing otherwise.

The bar writes to standard error, so piped standard output stays clean; it is quiet when
standard error is not a terminal or when the caller asks for quiet (``--quiet``).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tqdm import tqdm

#: What ``simulate(..., progress=)`` and ``Simulation(..., progress=)`` accept: ``None``
#: (a bar on a terminal, see ``step_progress``), a bool, or ``report(done, total)``.
ProgressArg = bool | Callable[[int, int], object] | None

#: Seconds a long call runs before its default bar appears.
BAR_DELAY = 2.0


def progress(total: int, description: str, quiet: bool = False) -> tqdm:
    """A progress bar over ``total`` units of work labelled ``description``; use it as a
    context manager and call ``update(n)``. Disabled when ``quiet`` or when standard
    error is not a terminal."""
    from tqdm import tqdm

    disabled = quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=description, disable=disabled, file=sys.stderr, leave=False)


def check_progress(value: object) -> ProgressArg:
    """``value`` if it is a valid ``progress`` argument; else a ``TypeError`` naming it."""
    if value is None or isinstance(value, bool) or callable(value):
        return value
    raise TypeError(
        "progress must be None, True, False or a callable report(done, total); "
        f"got {type(value).__name__}"
    )


@contextlib.contextmanager
def step_progress(
    value: ProgressArg, description: str
) -> Iterator[Callable[[int, int], object] | None]:
    """The ``report(done, total)`` to hand a native call for ``progress=value``, counted
    in steps: ``False`` nothing; a callable itself; ``True`` a bar on standard error;
    ``None`` (the default) the same bar, but only when standard error is a terminal and
    only once the call has lasted ``BAR_DELAY`` s — so scripts, pipes, notebooks
    and short calls print nothing. The bar is removed when the block ends."""
    value = check_progress(value)
    if value is False:
        yield None
        return
    if value is not None and value is not True:
        yield value
        return
    from tqdm import tqdm

    bar = tqdm(
        desc=description,
        unit="step",
        file=sys.stderr,
        leave=False,
        delay=BAR_DELAY if value is None else 0.0,
        disable=None if value is None else False,  # None: off unless a terminal
    )

    def report(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.update(done - bar.n)

    try:
        yield report
    finally:
        bar.close()
