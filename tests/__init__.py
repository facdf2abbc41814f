"""fsapio's Python tests, grouped by area; shared helpers in :mod:`tests.support`."""
