"""Helpers shared by the tests and the benchmarks: the independent NumPy reference
(:mod:`~tests.support.reference`, which never imports fsapio), the vectorised NumPy
pipeline built on it (:mod:`~tests.support.numpy_pipeline`) and test formations
(:mod:`~tests.support.formations`)."""
