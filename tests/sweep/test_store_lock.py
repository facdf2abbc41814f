"""The sweep store's directory lock (filelock): one writer at a time, in this process
and across processes; released on close."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsapio.sweeps.store import ResultStore, SweepError

META = {"digest": "d", "columns": [["run_id", "str"]], "source": "test"}


def test_a_second_writer_is_refused_until_the_first_closes(tmp_path: Path) -> None:
    out = tmp_path / "out"
    first = ResultStore.open(out, META, "csv", None)
    with pytest.raises(SweepError, match="another sweep is writing into it right now"):
        ResultStore.open(out, META, "csv", None)
    code = (
        "import sys; from fsapio.sweeps.store import ResultStore, SweepError\n"
        "try:\n"
        f"    ResultStore.open({str(out)!r}, {META!r}, 'csv', None)\n"
        "except SweepError as e:\n"
        "    print(e); sys.exit(3)\n"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert other.returncode == 3 and "another sweep is writing" in other.stdout
    first.close()
    second = ResultStore.open(out, META, "csv", None)
    second.close()
