"""The Examples sections of the API reference run and print what they say (doctest on
every module whose docstrings carry one)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "fsapio.runs",
    "fsapio.simulation",
    "fsapio.safety",
    "fsapio.indicators",
    "fsapio.optimizers",
    "fsapio.scenario",
    "fsapio.statistics",
    "fsapio.envs",
    "fsapio.envs.registration",
]


def _examples():
    finder = doctest.DocTestFinder(exclude_empty=True)
    for name in MODULES:
        if name.startswith("fsapio.envs"):
            pytest.importorskip("gymnasium")
            pytest.importorskip("pettingzoo")
        module = importlib.import_module(name)
        for test in finder.find(module, name):
            if test.examples:
                yield pytest.param(test, id=test.name)


@pytest.mark.parametrize("test", list(_examples()))
def test_docstring_example(test: doctest.DocTest) -> None:
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    output: list[str] = []
    runner.run(test, out=output.append)
    assert runner.failures == 0, "".join(output)


def test_the_examples_are_found() -> None:
    # A module list that finds nothing would make the test above vacuous.
    names = {param.values[0].name for param in _examples()}
    assert {"fsapio.runs.simulate", "fsapio.safety.zones", "fsapio.statistics.holm"} <= names
