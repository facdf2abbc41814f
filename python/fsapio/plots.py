"""``fsapio.plots``, the figures' first home: the same module as
``fsapio.figures.plots`` (``sys.modules`` holds one object under both names), so
code written as ``from fsapio import plots`` keeps running unchanged."""

import sys

from fsapio.figures import plots as _figures_plots

sys.modules[__name__] = _figures_plots
