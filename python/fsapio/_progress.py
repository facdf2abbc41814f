"""Progress bars for long work: a tqdm bar on a terminal, nothing otherwise.

The bar writes to standard error, so piped standard output stays clean; it is quiet when
standard error is not a terminal or when the caller asks for quiet (``--quiet``).
"""

from __future__ import annotations

import sys

from tqdm import tqdm


def progress(total: int, description: str, quiet: bool = False) -> tqdm:
    """A progress bar over ``total`` units of work labelled ``description``; use it as a
    context manager and call ``update(n)``. Disabled when ``quiet`` or when standard
    error is not a terminal."""
    disabled = quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=description, disable=disabled, file=sys.stderr, leave=False)
