"""``fsapio examples DIR``: the shipped example files, written where the tour expects
them, valid, current, and never over a folder that holds files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import fsapio
from fsapio.cli.examples import EXAMPLE_FILES, example_file
from fsapio.sweeps.spec import load_sweep


def cli(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fsapio", *map(str, args)], capture_output=True, text=True
    )


def test_every_file_is_written_and_listed(tmp_path: Path) -> None:
    out = tmp_path / "ex"
    done = cli("examples", out)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [str(out / name) for name in EXAMPLE_FILES]
    for name in EXAMPLE_FILES:
        assert (out / name).read_bytes() == example_file(name).read_bytes(), name
    assert (out / "manifest.json").is_file()


def test_a_folder_holding_files_is_refused_without_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "ex"
    out.mkdir()
    (out / "mine.txt").write_text("keep me", encoding="utf-8")
    refused = cli("examples", out)
    assert refused.returncode == 2
    assert "DIR:" in refused.stderr and "--overwrite" in refused.stderr
    assert (out / "mine.txt").read_text(encoding="utf-8") == "keep me"
    assert cli("examples", out, "--overwrite").returncode == 0
    assert not (out / "mine.txt").exists()


def test_the_scenario_files_load_and_paper_is_what_show_writes(tmp_path: Path) -> None:
    assert cli("examples", tmp_path / "ex").returncode == 0
    paper = fsapio.Scenario.load(tmp_path / "ex" / "scenarios" / "paper.toml")
    assert paper.to_toml() == fsapio.Scenario.paper(seed=0).to_toml()
    assert example_file("scenarios/paper.toml").read_text(encoding="utf-8") == (
        fsapio.Scenario.paper(seed=0).to_toml()
    ), "stale: regenerate with `fsapio show paper > python/fsapio/_examples/scenarios/paper.toml`"
    custom = fsapio.Scenario.load(tmp_path / "ex" / "scenarios" / "custom.toml")
    assert custom.n_drones == 7


def test_the_sweep_file_parses(tmp_path: Path) -> None:
    assert cli("examples", tmp_path / "ex").returncode == 0
    spec = load_sweep(tmp_path / "ex" / "sweep.toml")
    # its own comment: 3 x 3 points x 3 controllers x 10 seeds = 270 runs
    assert (len(spec.points), len(spec.controllers), len(spec.seeds)) == (9, 3, 10)


def test_an_unknown_example_is_named() -> None:
    with pytest.raises(ValueError, match=r"name: no example 'nope\.toml'"):
        example_file("nope.toml")
