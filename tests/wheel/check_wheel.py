"""The installed-wheel check of ``make test-wheel``: a fresh virtual environment
outside the checkout and, in an empty directory that holds no source but a copy of
``dist/``, every code block of the README between its tour markers
(``<!-- --8<-- [start:tour] -->`` … ``[end:tour]``), in order: ``python`` blocks with
the environment's interpreter, the other blocks as bash scripts with the environment's
``bin/`` first on ``PATH`` (so the README's ``pip install`` lines install the wheel and
its extras, every version pinned by ``requirements-dev.txt`` through ``PIP_CONSTRAINT``).
A block right after a ``<!-- test-wheel: skip (reason) -->`` line is not run (the
reason is printed). The one change made to the blocks: the 20-run comparisons
(``runs=20``, ``--runs 20``) fly 4 runs — the number of runs changes no code path.
Then ``import fsapio`` must come from that environment and ``fsapio run paper`` must
write its files. Also checks the wheel's contents (abi3 tag, the type stubs,
``py.typed``, the shipped examples) and that the sdist carries the Rust sources.

Run: python tests/wheel/check_wheel.py --dist dist [--keep]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


START, END = "<!-- --8<-- [start:tour] -->", "<!-- --8<-- [end:tour] -->"
SKIP = re.compile(r"<!-- test-wheel: skip \((.+?)\) -->\s*$")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\s*$", re.S | re.M)
FASTER = {"runs=20": "runs=4", "--runs 20": "--runs 4"}


@dataclass(frozen=True)
class Block:
    """One fenced code block of the README's tour."""

    line: int
    language: str
    code: str
    skip: str | None


def readme_blocks(text: str) -> list[Block]:
    """Every fenced block between the tour markers, with the skip reason of a block that
    follows a skip comment; the comparisons made faster (:data:`FASTER`, each exactly
    once in the tour)."""
    if text.count(START) != 1 or text.count(END) != 1:
        raise SystemExit(f"README.md: expected one {START} and one {END}")
    offset = text.index(START)
    section = text[offset : text.index(END)]
    for slow, fast in FASTER.items():
        if section.count(slow) != 1:
            raise SystemExit(f"README.md: the tour should hold exactly one {slow!r}")
        section = section.replace(slow, fast)
    blocks = []
    for match in FENCE.finditer(section):
        before = section[: match.start()].rstrip("\n").rsplit("\n", 1)[-1]
        skip = SKIP.match(before)
        line = text.count("\n", 0, offset + match.start()) + 1
        blocks.append(Block(line, match.group(1), match.group(2), skip and skip.group(1)))
    return blocks


def check_archives(dist: Path) -> Path:
    wheels = sorted(dist.glob("fsapio-*.whl"))
    sdists = sorted(dist.glob("fsapio-*.tar.gz"))
    if len(wheels) != 1 or len(sdists) != 1:
        raise SystemExit(f"{dist}: expected one wheel and one sdist; found {wheels + sdists}")
    wheel = wheels[0]
    if "-abi3-" not in wheel.name:
        raise SystemExit(f"{wheel.name}: not an abi3 wheel")
    names = set(zipfile.ZipFile(wheel).namelist())
    for needed in (
        "fsapio/py.typed",
        "fsapio/_fsapio.pyi",
        "fsapio/__init__.py",
        "fsapio/_examples/scenarios/paper.toml",
        "fsapio/_examples/sweep.toml",
        "fsapio/_examples/flight-logs/crossing.csv",
    ):
        if needed not in names:
            raise SystemExit(f"{wheel.name}: {needed} missing")
    if not any(re.fullmatch(r"fsapio/_fsapio\.abi3\.(so|pyd)", n) for n in names):
        raise SystemExit(f"{wheel.name}: no abi3 extension module in {sorted(names)}")
    members = tarfile.open(sdists[0]).getnames()
    for needed in ("crates/fsapio-core/src/lib.rs", "pyproject.toml", "Cargo.lock"):
        if not any(m.endswith(needed) for m in members):
            raise SystemExit(f"{sdists[0].name}: {needed} missing")
    return wheel


def run(command: list[str], cwd: Path, label: str, env: dict[str, str] | None = None) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.stderr.write(done.stdout[-4000:] + done.stderr[-4000:])
        raise SystemExit(f"{label}: exit {done.returncode}")
    print(f"  {label}: {seconds:.1f} s")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dist", type=Path, default=ROOT / "dist")
    parser.add_argument("--keep", action="store_true", help="keep the environment")
    args = parser.parse_args()
    check_archives(args.dist.resolve())
    base = Path(tempfile.mkdtemp(prefix="fsapio-wheel-"))
    if ROOT in base.parents:
        raise SystemExit(f"{base} is inside the checkout")
    venv, work = base / "venv", base / "work"
    work.mkdir()
    python = venv / "bin" / "python"
    print(f"wheel check in {base}:")
    try:
        run([sys.executable, "-m", "venv", str(venv)], base, "fresh venv")
        shutil.copytree(args.dist.resolve(), work / "dist", ignore=shutil.ignore_patterns(".*"))
        env = dict(os.environ)
        env.pop("VIRTUAL_ENV", None)
        env.pop("PYTHONPATH", None)
        env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
        env["PIP_CONSTRAINT"] = str(ROOT / "requirements-dev.txt")
        env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
        env["MPLBACKEND"] = "Agg"
        blocks = readme_blocks((ROOT / "README.md").read_text(encoding="utf-8"))
        for k, block in enumerate(blocks):
            kind = block.language or "shell"
            label = f"README block {k + 1}/{len(blocks)} (line {block.line}, {kind})"
            if block.skip is not None:
                print(f"  {label}: skipped — {block.skip}")
                continue
            if block.language == "python":
                script = work / f"block{k + 1}.py"
                script.write_text(block.code, encoding="utf-8")
                run([str(python), script.name], work, label, env)
            elif block.language in ("", "sh", "bash", "console"):
                script = work / f"block{k + 1}.sh"
                script.write_text("set -euo pipefail\n" + block.code, encoding="utf-8")
                run(["bash", script.name], work, label, env)
            else:
                raise SystemExit(
                    f"README.md line {block.line}: a {block.language!r} block in the tour"
                )
        where = subprocess.run(
            [str(python), "-c", "import fsapio; print(fsapio.__file__)"],
            cwd=work, capture_output=True, text=True, check=True,
        ).stdout.strip()  # fmt: skip
        if not Path(where).is_relative_to(venv):
            raise SystemExit(f"fsapio imported from {where}, not from the fresh environment")
        run([str(venv / "bin" / "fsapio"), "run", "paper", "--out", "paper"], work,
            "fsapio run paper")  # fmt: skip
        for name in ("metrics.json", "trajectory.csv", "scenario.toml"):
            if not (work / "paper" / name).is_file():
                raise SystemExit(f"fsapio run paper wrote no {name}")
        print("wheel check passed")
    finally:
        if not args.keep:
            shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
