"""Files survive interruption: written under a temporary name, then renamed.

A killed writer leaves the previous complete file (or none) under the final name, never
a truncated one. A hard kill (SIGKILL) can leave the hidden temporary sibling
(``.NAME.XXXX.suffix``) behind — nothing can remove it — but never a partial file under
``NAME``.
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import fsapio
from fsapio._atomic import atomic_open, atomic_path


def test_an_exception_mid_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "table.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError), atomic_open(target) as handle:
        handle.write("half a new ")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_a_clean_write_replaces_the_file_with_ordinary_permissions(tmp_path):
    target = tmp_path / "sub" / "figure.png"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.suffix == ".png"
        tmp.write_bytes(b"png")
    assert target.read_bytes() == b"png"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask


_WRITER = textwrap.dedent(
    """
    import sys
    import numpy as np
    import fsapio
    result = fsapio.simulate("paper", "apf", record_every=1)
    # Make each save slow enough (~100 ms) to be killed in the middle.
    result.indicators = np.random.default_rng(0).standard_normal((4001, 8, 60))
    print("ready", flush=True)
    while True:
        result.save(sys.argv[1])
    """
)


@pytest.mark.parametrize("delay", [0.05, 0.13, 0.29])
def test_killing_a_save_never_leaves_a_truncated_file(tmp_path, delay):
    target = tmp_path / "run.npz"
    writer = subprocess.Popen(
        [sys.executable, "-c", _WRITER, str(target)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert writer.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 60
        while not target.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert target.exists(), "the writer never finished a first save"
        time.sleep(delay)
        writer.send_signal(signal.SIGKILL)
        writer.wait(timeout=30)
    finally:
        if writer.poll() is None:
            writer.kill()
            writer.wait()
        writer.stdout.close()
    loaded = fsapio.load(target)
    assert loaded.indicators.shape == (4001, 8, 60)
    assert np.all(np.isfinite(loaded.positions))
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "run.npz"]
    assert all(name.startswith(".run.npz.") for name in leftovers), leftovers
