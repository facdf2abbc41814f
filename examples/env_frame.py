"""The figure of docs/envs.md: a frame of ``render_mode="rgb_array"`` — twelve drones
of the antipodal circle crossing at its centre, flown by fsa-apf (residual mode, zero
residual) through the CBF shield, at the step of the episode with the most drones out
of the safe zone.

    python examples/env_frame.py [OUT_DIR]      # default: docs/figures

Checks what it shows: at least one drone out of the safe zone.
"""

import sys
from pathlib import Path

import numpy as np
from PIL import Image

from fsapio import envs


def main(out_dir: Path) -> None:
    env = envs.parallel_env(
        "antipodal",
        scenario_options={"n": 12, "radius": 100.0, "noise": 1.0},
        action="residual",
        shield="cbf",
        render_mode="rgb_array",
    )
    env.reset(seed=0)
    zone = env.fields["zone"]
    best, frame = -1, None
    while env.agents:
        rows = env._worlds.observations()[0]
        unsafe = int((np.argmax(rows[:, zone], axis=1) > 0).sum())
        if unsafe > best:
            best, frame = unsafe, env.render()
        env.step({a: np.zeros(3) for a in env.agents})
    assert frame is not None and best > 0, "no drone left the safe zone"
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "env_frame.png"
    Image.fromarray(frame).save(path)
    print(f"wrote {path} ({best} of 12 drones out of the safe zone)")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures"))
