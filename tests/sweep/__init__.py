"""Parameter sweeps (fsapio.sweeps): files, runs, stores, summaries, Dask."""
