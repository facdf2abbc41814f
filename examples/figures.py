"""The figures of docs/figures.md: the paper scenario under FSA-PIO, an APF/FSA-PIO
comparison, and the animation.

    python examples/figures.py [OUT_DIR]      # default: docs/figures

Checks what it shows: the conflicts marked on the top view are the run's conflicts.
"""

import sys
from pathlib import Path

import fsapio
from fsapio.figures import plots


def main(out_dir: Path) -> None:
    result = fsapio.simulate("paper", controller="fsa-pio")
    conflicts = plots.find_conflicts(result)
    assert len(conflicts) == result.metrics["conflicts"], "top view and metrics disagree"
    for path in plots.save_run_figures(result, out_dir):
        print(f"wrote {path}")
    comparison = fsapio.compare("paper", controllers=("apf", "fsa-pio"), runs=3)
    print(f"wrote {plots.save_comparison_figure(comparison, out_dir / 'comparison.png')}")
    print(f"wrote {plots.animate(result, out_dir / 'flight.gif', fps=15, max_frames=150)}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures"))
