"""Parameter sweeps and Monte-Carlo studies (``docs/sweeps.md``).

:mod:`~fsapio.sweeps.spec` is what a sweep runs (:class:`SweepSpec`, :func:`load_sweep`),
:mod:`~fsapio.sweeps.load` checks a sweep file's content, :mod:`~fsapio.sweeps.runner`
runs it locally or on Dask (:func:`sweep`), :mod:`~fsapio.sweeps.store` writes and
reads the results, :mod:`~fsapio.sweeps.summary` tabulates and plots them.
"""

from fsapio.sweeps.runner import SweepResult, sweep
from fsapio.sweeps.spec import SweepSpec, load_sweep
from fsapio.sweeps.store import SweepError

__all__ = ["SweepError", "SweepResult", "SweepSpec", "load_sweep", "sweep"]
