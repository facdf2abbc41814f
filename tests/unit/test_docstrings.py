"""Every public name of ``fsapio.__all__`` has a docstring, and so has every public
method and property of its classes: read statically by griffe, the library the API
reference (``make docs``) is built with, so a name documented here is documented
there (the type stubs ``_fsapio.pyi`` stand for the compiled module). Inherited
docstrings (``RuntimeError``'s, ``float``'s) do not count."""

from __future__ import annotations

from pathlib import Path

import pytest

import fsapio

griffe = pytest.importorskip("griffe")

PYTHON = Path(fsapio.__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def package():
    return griffe.load("fsapio", search_paths=[str(PYTHON)], allow_inspection=False)


def _doc(obj) -> str:
    return obj.docstring.value.strip() if obj.docstring else ""


def test_every_public_name_has_a_docstring(package) -> None:
    missing = []
    for name in fsapio.__all__:
        obj = package[name]
        target = obj.final_target if obj.is_alias else obj
        if not _doc(target):
            missing.append(name)
        if target.is_class:
            for member_name, member in target.members.items():
                if member_name.startswith("_") or member.is_alias:
                    continue
                if (member.is_function or "property" in member.labels) and not _doc(member):
                    missing.append(f"{name}.{member_name}")
    assert not missing, f"public names without a docstring: {', '.join(missing)}"


def test_the_api_reference_lists_every_public_name() -> None:
    api = (PYTHON.parent / "docs" / "api.md").read_text(encoding="utf-8")
    absent = [n for n in fsapio.__all__ if f"::: fsapio.{n}\n" not in api and n != "__version__"]
    assert not absent, f"docs/api.md does not document: {', '.join(absent)}"
