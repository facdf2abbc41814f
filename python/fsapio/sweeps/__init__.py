"""Parameter sweeps and Monte-Carlo studies (``docs/sweeps.md``).

``spec`` is what a sweep runs ([`SweepSpec`][fsapio.SweepSpec], [`load_sweep`][fsapio.load_sweep]),
``load`` checks a sweep file's content, ``runner``
runs it locally or on Dask ([`sweep`][fsapio.sweep]), ``store`` writes and
reads the results, [`summary`][fsapio.sweeps.summary] tabulates and plots them.
"""

from fsapio.sweeps.runner import SweepResult, sweep
from fsapio.sweeps.spec import SweepSpec, load_sweep
from fsapio.sweeps.store import SweepError

__all__ = ["SweepError", "SweepResult", "SweepSpec", "load_sweep", "sweep"]
