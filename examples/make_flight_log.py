"""Writes the synthetic flight log that ``fsapio examples`` ships for ``fsapio score``
(``python/fsapio/_examples/flight-logs/crossing.csv``).

It is made from a simulated flight, degraded the way a real log is: ``fsapio.simulate``
of the built-in ``crossing`` scenario under ``fsa-apf`` (seed 0), sampled at 1 Hz,
positions only (no velocities: ``fsapio score`` derives them), rounded to 1 cm, and
drone 3 missing from t = 10 s to t = 15 s (a lost link). Not a real flight: a file with
the shape of one, to try the command on.

Run: .venv/bin/python examples/make_flight_log.py
then: fsapio examples ex && fsapio score ex/flight-logs/crossing.csv
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import fsapio

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "fsapio"
OUT = PACKAGE / "_examples" / "flight-logs" / "crossing.csv"


def main() -> None:
    result = fsapio.simulate(fsapio.Scenario.named("crossing"), "fsa-apf", seed=0)
    every = round(1.0 / (result.times[1] - result.times[0]))
    lines = ["t,id,x,y,z"]
    for t, positions in zip(result.times[::every], result.positions[::every], strict=True):
        for i, (x, y, z) in enumerate(np.round(positions, 2)):
            if i == 3 and 10.0 <= t <= 15.0:
                continue  # the lost link
            lines.append(f"{t:g},{i},{x:.2f},{y:.2f},{z:.2f}")
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT} ({len(lines) - 1} rows)")


if __name__ == "__main__":
    main()
