"""The installed-wheel check of ``make test-wheel``: a fresh virtual environment
outside the checkout, the built wheel installed into it with pip (dependencies pinned
by ``requirements-dev.txt`` as constraints), then, from an empty directory that holds
no source, ``import fsapio`` must come from that environment, the README's tour
(its first ``python`` block under "A five-minute tour", its Monte-Carlo comparison cut
from 20 runs to 4: the number of runs changes no code path) must run, and
``fsapio run paper`` must write its files. Also checks the wheel's contents (abi3
tag, the type stubs and ``py.typed``) and that the sdist carries the Rust sources.

Run: python tests/wheel/check_wheel.py --dist dist [--keep]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def tour() -> str:
    """The README's tour: the first python block after its heading, with its one
    ``runs=20`` comparison flying 4 runs (80 flights were most of the check's time)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## A five-minute tour", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    if match is None:
        raise SystemExit("README.md: no python block under 'A five-minute tour'")
    code = match.group(1)
    if code.count("runs=20") != 1:
        raise SystemExit("README.md: the tour should hold exactly one `runs=20` comparison")
    return code.replace("runs=20", "runs=4")


def check_archives(dist: Path) -> Path:
    wheels = sorted(dist.glob("fsapio-*.whl"))
    sdists = sorted(dist.glob("fsapio-*.tar.gz"))
    if len(wheels) != 1 or len(sdists) != 1:
        raise SystemExit(f"{dist}: expected one wheel and one sdist; found {wheels + sdists}")
    wheel = wheels[0]
    if "-abi3-" not in wheel.name:
        raise SystemExit(f"{wheel.name}: not an abi3 wheel")
    names = set(zipfile.ZipFile(wheel).namelist())
    for needed in ("fsapio/py.typed", "fsapio/_fsapio.pyi", "fsapio/__init__.py"):
        if needed not in names:
            raise SystemExit(f"{wheel.name}: {needed} missing")
    if not any(re.fullmatch(r"fsapio/_fsapio\.abi3\.(so|pyd)", n) for n in names):
        raise SystemExit(f"{wheel.name}: no abi3 extension module in {sorted(names)}")
    members = tarfile.open(sdists[0]).getnames()
    for needed in ("crates/fsapio-core/src/lib.rs", "pyproject.toml", "Cargo.lock"):
        if not any(m.endswith(needed) for m in members):
            raise SystemExit(f"{sdists[0].name}: {needed} missing")
    return wheel


def run(command: list[str], cwd: Path, label: str) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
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
    wheel = check_archives(args.dist.resolve())
    base = Path(tempfile.mkdtemp(prefix="fsapio-wheel-"))
    if ROOT in base.parents:
        raise SystemExit(f"{base} is inside the checkout")
    venv, work = base / "venv", base / "work"
    work.mkdir()
    python = venv / "bin" / "python"
    print(f"wheel check in {base}:")
    try:
        run([sys.executable, "-m", "venv", str(venv)], base, "fresh venv")
        run(
            [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
             "-c", str(ROOT / "requirements-dev.txt"), str(wheel)],
            work,
            "pip install the wheel",
        )  # fmt: skip
        where = subprocess.run(
            [str(python), "-c", "import fsapio; print(fsapio.__file__)"],
            cwd=work, capture_output=True, text=True, check=True,
        ).stdout.strip()  # fmt: skip
        if not Path(where).is_relative_to(venv):
            raise SystemExit(f"fsapio imported from {where}, not from the fresh environment")
        (work / "tour.py").write_text(tour(), encoding="utf-8")
        run([str(python), "tour.py"], work, "README tour")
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
