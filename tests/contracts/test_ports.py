"""Tests never bind fixed ports: every Dask cluster a test (or benchmark) starts has
no dashboard and lets the OS pick its ports, so the suite passes on a machine where
port 8786/8787 is taken by anyone's Dask."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCES = sorted([*ROOT.glob("tests/**/*.py"), *ROOT.glob("benchmarks/*.py")])


def calls(text: str, name: str) -> list[str]:
    """The argument text of every call ``name(...)`` (balanced parentheses)."""
    found = []
    for match in re.finditer(rf"\b{re.escape(name)}\(", text):
        depth, start = 1, match.end()
        end = start
        while depth and end < len(text):
            depth += {"(": 1, ")": -1}.get(text[end], 0)
            end += 1
        found.append(text[start : end - 1])
    return found


def test_sources_were_found() -> None:
    assert any(p.name == "test_sweep.py" for p in SOURCES)


def test_every_local_cluster_has_no_dashboard() -> None:
    for path in SOURCES:
        if path.name == "test_ports.py":
            continue
        for args in calls(path.read_text(encoding="utf-8"), "LocalCluster"):
            assert "dashboard_address=None" in args or 'dashboard_address=":0"' in args, (
                path,
                args,
            )
            assert not re.search(r"scheduler_port\s*=\s*[1-9]", args), (path, args)


def test_no_fixed_port_in_a_test() -> None:
    """No literal port: ``--port N`` / ``port=N`` with N > 0, or ``host:8786``-style
    addresses, outside comments and docstrings' examples."""
    pattern = re.compile(r"(--port\"?,\s*\"[1-9]\d*\"|port\s*=\s*[1-9]\d*|:87[89]\d\b)")
    for path in SOURCES:
        if path.name == "test_ports.py":
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("#", 1)[0]
            assert not pattern.search(code), f"{path}:{number}: {line.strip()}"


def test_dask_command_line_servers_have_no_dashboard() -> None:
    for path in SOURCES:
        text = path.read_text(encoding="utf-8")
        for server in ("dask_scheduler", "dask_worker"):
            for match in re.finditer(rf"distributed\.cli\.{server}\"", text):
                window = text[match.start() : match.start() + 300]
                assert "--no-dashboard" in window, (path, server)
