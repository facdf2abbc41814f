"""``fsapio compare --baseline/--interval``: paired tests in every file written."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from fsapio.cli import main


def test_compare_with_a_baseline_writes_paired_tests(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cmp"
    argv = ["compare", "paper", "--controllers", "apf,fsa-apf", "--runs", "4", "--seed", "2",
            "--baseline", "apf", "--interval", "t", "--no-figures", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "Paired against apf" in printed and "95% CI, Student t" in printed
    table = printed.split("\nwrote ")[0]  # the last line names the folder: any length
    assert max(len(line) for line in table.splitlines()) <= 100
    assert "frame: the general frame general-1" in printed
    data = json.loads((out / "table.json").read_text())
    assert data["baseline"] == "apf" and data["interval"] == "t"
    assert data["interval_name"] == "Student t"
    assert data["paired_test"] == "two-sided Wilcoxon signed-rank (zero differences dropped)"
    assert data["multiplicity"] == "Holm across the metrics of each controller"
    assert set(data["paired"]) == {"fsa-apf"}
    test = data["paired"]["fsa-apf"]["min_separation"]
    assert set(test) == {"difference", "low", "high", "note", "p_value", "p_floor",
                         "at_floor", "p_holm", "n", "n_nonzero"}  # fmt: skip
    assert test["n"] == 4 and test["p_floor"] == pytest.approx(2 / 2 ** test["n_nonzero"])
    assert test["p_holm"] >= test["p_value"]
    assert len(data["per_run"]["apf"]) == 4 and data["units"]["min_separation"] == "m"
    assert data["frame"]["calibration"] == "danger-weighted"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["frame"] == data["frame"]
    assert (out / "safety_model.json").exists()
    with open(out / "table.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    row = next(r for r in rows if r["controller"] == "fsa-apf" and r["metric"] == "min_separation")
    assert row["baseline"] == "apf" and row["interval"] == "t"
    assert float(row["difference"]) == pytest.approx(
        data["paired"]["fsa-apf"]["min_separation"]["difference"]
    )
    assert "Paired against apf" in (out / "table.md").read_text()


def test_a_baseline_not_compared_is_an_error(tmp_path: Path, capsys) -> None:
    argv = ["compare", "paper", "--controllers", "apf,pio", "--runs", "1",
            "--baseline", "pso", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 2
    assert "--baseline 'pso' must be one of --controllers apf,pio" in capsys.readouterr().err
