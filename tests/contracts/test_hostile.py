"""Hostile input at the Python edges: seeds at and beyond 2**64 - 1, sweeps too large to
expand, byte-order marks, empty formations, truncated result files, impossible
durations, result folders. Every refusal asserts the exact exception type (or exit
status) and that the message names the argument; what could abort the process (an
allocation sized by the input) runs in a subprocess under a memory limit, so that an
abort fails the test instead of killing the session."""

from __future__ import annotations

import argparse
import json
import pickle
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fsapio
from fsapio import ConfigError, Formation, Scenario, SweepSpec
from fsapio._result_dir import ResultDirError, check_out, result_folder
from fsapio.cli import main
from fsapio.cli._common import MAX_SEED, output_folder, seed_int

U64_MAX = 2**64 - 1
TINY = Scenario.antipodal(3).with_parameters({"sim.duration": 0.2})
SWEEP = {"scenario": "antipodal", "controllers": ["apf"]}


def in_subprocess(code: str, memory_gb: float = 1.5) -> subprocess.CompletedProcess[str]:
    """Runs ``code`` in a fresh interpreter whose address space is capped: an
    allocation sized by the input fails there (MemoryError or an abort, status -6)
    instead of exhausting the machine."""
    limit = int(memory_gb * 2**30)

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=cap,
        check=False,
    )


def cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    status = main([str(a) for a in args])
    return status, capsys.readouterr().err


# ------------------------------------------------------------------------- seeds
@given(st.integers(min_value=-(2**70), max_value=2**70))
def test_the_cli_seed_type_takes_exactly_the_api_range(value: int) -> None:
    if 0 <= value <= U64_MAX:
        assert seed_int(str(value)) == value
    else:
        with pytest.raises(argparse.ArgumentTypeError) as refused:
            seed_int(str(value))
        assert "must be" in str(refused.value) and str(value) in str(refused.value)


@settings(max_examples=40, deadline=None)
@given(
    st.one_of(
        st.integers(min_value=U64_MAX - 3, max_value=U64_MAX + 3),
        st.integers(min_value=-3, max_value=3),
        st.integers(min_value=2**64, max_value=2**80),
    )
)
def test_every_seed_entry_point_takes_the_u64_range_and_names_seed(seed: int) -> None:
    calls = {
        "Scenario.named": lambda: Scenario.named("paper", seed=seed),
        "Scenario.antipodal": lambda: Scenario.antipodal(3, seed=seed),
        "simulate": lambda: fsapio.simulate(TINY, "apf", seed=seed, record_every=10**6),
        "Simulation": lambda: fsapio.Simulation(TINY, "apf", seed=seed),
    }
    for name, call in calls.items():
        if 0 <= seed <= U64_MAX:
            call()
        else:
            with pytest.raises(ValueError, match=r"^seed must be") as refused:
                call()
            assert str(seed) in str(refused.value), name


def test_compare_names_seed_and_runs_when_the_last_seed_overflows() -> None:
    assert fsapio.compare(TINY, ("apf",), runs=1, seed=U64_MAX).runs == 1
    with pytest.raises(ValueError, match=r"^seed \+ runs - 1 = 18446744073709551616 is beyond"):
        fsapio.compare(TINY, ("apf",), runs=2, seed=U64_MAX)


@pytest.mark.parametrize("command", [["run", "paper"], ["compare", "paper"], ["show", "paper"]])
def test_cli_seed_beyond_u64_is_a_usage_error(
    capsys: pytest.CaptureFixture[str], command: list[str]
) -> None:
    status, err = cli(capsys, *command, "--seed", str(2**64))
    assert status == 2
    assert err.startswith(
        f"fsapio: error: argument --seed: must be in [0, 2**64 - 1 = {MAX_SEED}] "
        f"(seeds are unsigned 64-bit); got {2**64}"
    )


def test_cli_takes_the_largest_seed(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["show", "paper", "--seed", str(U64_MAX)])
    out = capsys.readouterr().out
    assert status == 0 and out == Scenario.paper(seed=U64_MAX).to_toml()


# ------------------------------------------------------------------------ sweeps
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(min_value=-(2**65), max_value=2**65), min_size=1, max_size=6))
def test_sweep_seed_lists_take_the_u64_range_and_name_the_entry(seeds: list[int]) -> None:
    bad = next((k for k, s in enumerate(seeds) if not 0 <= s <= U64_MAX), None)
    twice = next((k for k, s in enumerate(seeds) if s in seeds[:k]), None)
    if bad is None and twice is None:
        spec = SweepSpec.from_dict({**SWEEP, "seeds": seeds, "metrics": ["conflicts"]})
        assert spec.seeds == tuple(seeds)
        kind = dict(spec.columns())["seed"]
        assert kind == ("uint" if max(seeds) > 2**63 - 1 else "int")
        return
    with pytest.raises(ConfigError) as refused:
        SweepSpec.from_dict({**SWEEP, "seeds": seeds, "metrics": ["conflicts"]})
    key = refused.value.key
    if bad is not None:
        assert key == f"seeds[{bad}]"
        assert "[0, 2**64 - 1" in refused.value.problem
    else:
        assert key == f"seeds[{twice}]" and "listed twice" in refused.value.problem


def test_a_sweep_with_the_largest_seed_runs_and_stores_it(tmp_path: Path) -> None:
    pytest.importorskip("pyarrow")
    spec = {
        **SWEEP,
        "seeds": [U64_MAX],
        "metrics": ["conflicts"],
        "fixed": {"sim": {"duration": 0.5}, "swarm": {"n": 3}},
    }
    result = fsapio.sweep(spec, out=tmp_path / "s", summary=False)
    assert [row["seed"] for row in result.rows] == [U64_MAX]
    from fsapio.sweeps.store import load_results

    assert [row["seed"] for row in load_results(tmp_path / "s")[1]] == [U64_MAX]


@pytest.mark.parametrize(
    ("data", "key", "needle"),
    [
        ({"seeds": 10**9}, "seeds", "1000000000 seeds is beyond the limit of 1000000 runs"),
        ({"seeds": 2**64}, "seeds", "is beyond the limit of 1000000 runs"),
        (
            {"controllers": ["apf", "pio"], "seeds": 600_000},
            "seeds",
            "2 controllers × 600000 seeds = 1200000 runs, beyond the limit of 1000000",
        ),
        (
            {
                "grid": {
                    "apf": {
                        "k_r": [1.0 + i for i in range(2000)],
                        "k_a": [1.0 + i / 100 for i in range(2000)],
                    }
                }
            },
            "grid",
            "2000 × 2000 = 4000000 points × 1 runs each (controllers × seeds) = 4000000 runs, "
            "beyond the limit of 1000000",
        ),
        ({"fixed": {"swarm": {"n": 10**9}}}, "fixed.swarm.n", "beyond the limit of 100000"),
        ({"grid": {"swarm": {"n": [5, 2**70]}}}, "grid.swarm.n[1]", "beyond the limit of 100000"),
    ],
    ids=["seeds-1e9", "seeds-2**64", "controllers-x-seeds", "grid-2000x2000", "n-1e9", "n-2**70"],
)
def test_a_sweep_too_large_is_refused_before_it_is_expanded(
    data: dict, key: str, needle: str
) -> None:
    """In a subprocess capped at 1.5 GB: before the fix, seeds = 10**9 grew to 23 GB
    and swarm.n = 10**9 aborted the process in a native allocation."""
    spec = json.dumps({**SWEEP, "metrics": ["conflicts"], **data})
    done = in_subprocess(
        f"""
        import json, fsapio
        try:
            fsapio.SweepSpec.from_dict(json.loads({spec!r}))
        except fsapio.ConfigError as err:
            print(json.dumps([type(err).__name__, err.key, err.problem]))
        """
    )
    assert done.returncode == 0, done.stderr[-2000:]
    kind, got_key, problem = json.loads(done.stdout)
    assert (kind, got_key) == ("ConfigError", key)
    assert needle in problem


def test_a_sweep_file_with_a_byte_order_mark_is_read(tmp_path: Path) -> None:
    body = 'scenario = "paper"\ncontrollers = ["apf"]\nseeds = 2\nmetrics = ["conflicts"]\n'
    plain, marked = tmp_path / "plain.toml", tmp_path / "marked.toml"
    plain.write_text(body, encoding="utf-8")
    marked.write_bytes(b"\xef\xbb\xbf" + body.encode())
    assert fsapio.load_sweep(marked).digest() == fsapio.load_sweep(plain).digest()
    # only one mark, and only at the start: anything else is still invalid TOML
    twice = tmp_path / "twice.toml"
    twice.write_bytes(b"\xef\xbb\xbf\xef\xbb\xbf" + body.encode())
    with pytest.raises(ConfigError, match=r"twice\.toml: invalid TOML"):
        fsapio.load_sweep(twice)


def test_a_sweep_path_that_is_a_folder(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as refused:
        fsapio.load_sweep(tmp_path)
    assert str(refused.value).startswith(f"{tmp_path}: ")


# -------------------------------------------------------------- scenarios, files
def test_empty_or_wrong_formations_name_formations() -> None:
    with pytest.raises(ValueError, match=r"^formations is empty; give at least one"):
        Scenario(formations=[])
    with pytest.raises(TypeError, match=r"^formations must be a sequence of fsapio.Formation"):
        Scenario(formations=Formation(np.zeros((1, 3)), [0, 0, 0], [100, 0, 0]))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^formations\[1\] must be a fsapio.Formation"):
        Scenario(formations=[Formation(np.zeros((1, 3)), [0, 0, 0], [100, 0, 0]), 1])  # type: ignore[list-item]


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    path = tmp_path_factory.mktemp("npz") / "run.npz"
    fsapio.simulate(TINY, "apf").save(path)
    return path.read_bytes()


def test_a_directory_offset_outside_the_file_is_a_value_error(
    tmp_path: Path, saved_run: bytes
) -> None:
    # Byte n-4 lies in the end-of-central-directory record's directory offset: zipfile
    # then seeks before the file's start, an OSError (EINVAL) that is the damage's, not
    # the file system's (found by the property test below).
    damaged = bytearray(saved_run)
    damaged[-4] ^= 1
    path = tmp_path / "damaged.npz"
    path.write_bytes(bytes(damaged))
    with pytest.raises(ValueError, match="not a readable fsapio result") as caught:
        fsapio.load(path)
    assert str(caught.value).startswith(f"{path}: ")


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_a_damaged_result_file_is_a_value_error_naming_it(
    tmp_path: Path, saved_run: bytes, data: st.DataObject
) -> None:
    n = len(saved_run)
    how = data.draw(st.sampled_from(["truncate", "flip"]))
    at = data.draw(st.integers(min_value=0, max_value=n - 1))
    if how == "truncate":
        damaged = saved_run[:at]
    else:
        damaged = bytearray(saved_run)
        damaged[at] ^= data.draw(st.integers(min_value=1, max_value=255))
        damaged = bytes(damaged)
    path = tmp_path / "damaged.npz"
    path.write_bytes(damaged)
    try:
        fsapio.load(path)  # a flip in a zip comment or padding can leave it readable
    except ValueError as error:
        assert str(error).startswith(f"{path}: "), error
    else:
        assert how == "flip"


def test_a_missing_result_file_stays_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        fsapio.load(tmp_path / "none.npz")
    (tmp_path / "empty.npz").write_bytes(b"")
    with pytest.raises(ValueError, match=r"empty\.npz: not a readable fsapio result"):
        fsapio.load(tmp_path / "empty.npz")


@pytest.mark.parametrize("kind", ["text", "pickle", "npy"])
def test_a_file_of_another_kind_is_named_without_unsafe_advice(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "other.npz"
    if kind == "text":
        path.write_text("t,id,x,y,z\n0,a,0,0,0\n")
    elif kind == "pickle":
        path.write_bytes(pickle.dumps({"positions": [1, 2, 3]}))
    else:
        np.save(path.with_suffix(".npy"), np.zeros(3))
        path.write_bytes(path.with_suffix(".npy").read_bytes())
    with pytest.raises(ValueError) as raised:
        fsapio.load(path)
    message = str(raised.value)
    assert message.startswith(f"{path}: not a readable fsapio result"), message
    assert "pickle" not in message, message  # np.load's advice to allow_pickle is unsafe


def test_a_duration_too_long_to_record_names_the_options_the_cli_has(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "d"
    status, err = cli(capsys, "run", "antipodal", "--duration", "4e5", "--out", out, "--quiet")
    assert status == 2
    assert err.startswith("fsapio: error: --duration 400000 s: the recording would take ")
    assert "give a shorter --duration, or a larger sim.dt than 0.05 s in a scenario file" in err
    assert "record_every" not in err and "max_recording_bytes" not in err
    # beyond the step limit (10^7 steps of a flight) the same options are named
    status, err = cli(capsys, "run", "antipodal", "--duration", "1e9", "--out", out, "--quiet")
    assert status == 2
    assert err.startswith("fsapio: error: --duration 1e+09 s: a flight of sim.duration = ")
    assert "beyond the limit of 10000000 steps per flight; give a shorter --duration" in err
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ result folders
@pytest.mark.parametrize("text", ["", " ", ".", "..", "/", "a/..", "./"])
def test_out_must_name_a_folder(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match=r"^expected a folder name"):
        output_folder(text)
    if text.strip():
        with pytest.raises(ResultDirError, match=r"^--out: expected a folder name"):
            check_out(Path(text), overwrite=True)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    names=st.lists(
        st.text("abcxyz._-", min_size=1, max_size=8).filter(lambda s: s not in (".", "..")),
        max_size=4,
        unique=True,
    ),
    overwrite=st.booleans(),
    fail=st.booleans(),
)
def test_a_result_folder_is_whole_or_the_earlier_one(
    tmp_path_factory: pytest.TempPathFactory, names: list[str], overwrite: bool, fail: bool
) -> None:
    root = tmp_path_factory.mktemp("out")
    out = root / "res"
    out.mkdir()
    for name in names:
        (out / name).write_text("earlier")
    before = {p.name: p.read_text() for p in out.iterdir()}
    if names and not overwrite:
        with pytest.raises(ResultDirError, match=r"^--out: .* already holds"):
            check_out(out, overwrite)
        return
    try:
        with result_folder(out, {"seed": 1}, overwrite) as folder:
            (folder / "new.txt").write_text("new")
            if fail:
                raise RuntimeError("mid-write")
    except RuntimeError:
        assert {p.name: p.read_text() for p in out.iterdir()} == before
    else:
        assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "new.txt"]
    assert sorted(p.name for p in root.iterdir()) == ["res"]  # no partial, no old


def test_a_file_as_out_is_refused(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x")
    with pytest.raises(ResultDirError, match=r"^--out: .*f exists and is not a folder"):
        check_out(tmp_path / "f", overwrite=True)


def test_hostile_calls_never_print_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    """One more pass through the CLI: each of these is exit 2 with one line."""
    cases = [
        ["run", "paper", "--seed", "-1"],
        ["run", "paper", "--seed", "1e3"],
        ["run", "paper", "--out", ""],
        ["compare", "paper", "--seed", str(U64_MAX), "--runs", "2", "--no-figures"],
        ["compare", "paper", "--runs", "0"],
        ["score", "nope.csv", "--out", "."],
    ]
    for args in cases:
        status, err = cli(capsys, *args)
        assert status == 2, (args, err)
        assert err.startswith("fsapio: error: ") and err.count("\n") == 1, (args, err)


def test_a_folder_filled_meanwhile_is_not_replaced(tmp_path: Path) -> None:
    out = tmp_path / "res"
    with pytest.raises(ResultDirError, match=r"was filled by another process"):
        with result_folder(out, {"seed": 0}) as folder:
            (folder / "mine.txt").write_text("mine")
            out.mkdir()
            (out / "theirs.txt").write_text("theirs")  # a concurrent run finished first
    assert [p.name for p in out.iterdir()] == ["theirs.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]
