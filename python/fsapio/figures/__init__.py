"""Figures of a run and of a comparison (matplotlib).

``fsapio.figures.plots`` gathers the drawing modules and writes the files; its
public names are re-exported here, so ``fsapio.figures.save_run_figures`` is
``fsapio.figures.plots.save_run_figures``. ``docs/figures.md`` shows each figure.
"""

from fsapio.figures.plots import (
    FIGURE_DPI,
    FORMATS,
    MAX_DRAWN_DRONES,
    MAX_DRAWN_STEPS,
    ZONE_COLORS,
    ZONE_LABELS,
    ProximityEvents,
    animate,
    find_collisions,
    find_conflicts,
    plot_3d,
    plot_comparison,
    plot_scores,
    plot_separation,
    plot_top_view,
    plot_zone_timeline,
    save_comparison_figure,
    save_run_figures,
    save_score_figures,
)

__all__ = [
    "FIGURE_DPI",
    "FORMATS",
    "MAX_DRAWN_DRONES",
    "MAX_DRAWN_STEPS",
    "ZONE_COLORS",
    "ZONE_LABELS",
    "ProximityEvents",
    "animate",
    "find_collisions",
    "find_conflicts",
    "plot_3d",
    "plot_comparison",
    "plot_scores",
    "plot_separation",
    "plot_top_view",
    "plot_zone_timeline",
    "save_comparison_figure",
    "save_run_figures",
    "save_score_figures",
]
