"""The package's import rules: no fsapio import inside a function except the
listed lazy ones (each defers a heavy optional library to the call that needs it), no
private name imported from another fsapio module, and the modules users imported before
the package was laid out in folders still import."""

from __future__ import annotations

import ast
from pathlib import Path

import fsapio

PACKAGE = Path(fsapio.__file__).parent

# (file, imported module): why the import waits for the call.
LAZY = {
    ("cli/_common.py", "fsapio.figures.plots"): "matplotlib, only for commands that plot",
    ("sweeps/runner.py", "fsapio._progress"): "tqdm, only when a sweep runs",
    ("sweeps/load.py", "fsapio._progress"): "tqdm, only when a sweep is read",
    ("envs/rendering.py", "fsapio.figures._common"): "matplotlib, only when an env renders",
}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        yield path.relative_to(PACKAGE).as_posix(), ast.parse(path.read_text(encoding="utf-8"))


def _imported(node: ast.AST) -> list[str]:
    if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
        return [node.module]
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    return []


def test_fsapio_imports_inside_functions_are_only_the_listed_lazy_ones() -> None:
    found = set()
    for name, tree in _modules():
        for function in ast.walk(tree):
            if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(function):
                    for module in _imported(node):
                        if module == "fsapio" or module.startswith("fsapio."):
                            found.add((name, module))
    assert found == set(LAZY), f"unlisted: {found - set(LAZY)}; gone: {set(LAZY) - found}"


def test_no_private_name_is_imported_from_another_module() -> None:
    crossing = []
    for name, tree in _modules():
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                if not node.module.startswith("fsapio"):
                    continue
                for alias in node.names:
                    private = alias.name.startswith("_") and not alias.name.startswith("__")
                    if private and not _is_submodule(node.module, alias.name):
                        crossing.append(f"{name}: from {node.module} import {alias.name}")
    assert crossing == []


def _is_submodule(package: str, name: str) -> bool:
    """True when ``from package import name`` imports a module (a private module is the
    package's own business, e.g. the compiled ``_fsapio``), not a name defined in one."""
    folder = PACKAGE.joinpath(*package.split(".")[1:])
    return (
        (folder / f"{name}.py").is_file()
        or (folder / name).is_dir()
        or any(folder.glob(f"{name}.*.so"))
    )


def test_the_first_name_of_the_figures_module_still_imports_it() -> None:
    from fsapio import plots
    from fsapio.figures import plots as figures_plots

    assert plots is figures_plots
