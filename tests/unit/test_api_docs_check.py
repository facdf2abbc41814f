"""The API reference's checker (tools/check_api_docs.py, run by `make docs`) fails when it
should: on a tiny fake package and a fake built page, every kind of problem it exists
for is reported, and a clean package passes."""

from __future__ import annotations

import importlib.util
import sys
import textwrap
from pathlib import Path

import griffe
import pytest

CHECKER = Path(__file__).resolve().parents[2] / "tools" / "check_api_docs.py"


@pytest.fixture(scope="module")
def checker():
    spec = importlib.util.spec_from_file_location("check_api_docs", CHECKER)
    module = importlib.util.module_from_spec(spec)
    sys.modules["check_api_docs"] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules["check_api_docs"]


FAKE = '''
"""A fake package."""

__all__ = ["LIMIT", "Thing", "documented", "half_documented"]

LIMIT = 3
"""An exported constant the fake site does not render."""


def documented(a, b=1, *args, c, **kwargs):
    """Fine.

    Parameters
    ----------
    a, b
        Two numbers.
    *args
        More.
    c
        A keyword.
    **kwargs
        The rest.
    """


def half_documented(a, b, *, c=None):
    """Names only ``a`` and a role: :class:`Thing`.

    Parameters
    ----------
    a
        A number.
    """


def prose_only(x):
    """Mentions ``x`` in prose, in no Parameters section."""


def no_docstring(x):
    pass


def returns_undocumented(x: int) -> int:
    """Returns something, in no Returns section.

    Parameters
    ----------
    x
        A number.
    """


def returns_documented(x: int) -> int:
    """Returns something.

    Parameters
    ----------
    x
        A number.

    Returns
    -------
    int
        ``x``.
    """


class Thing:
    """A class whose constructor takes x and y; y is missing.

    Parameters
    ----------
    x
        The first.
    """

    def __init__(self, x, y):
        self.x, self.y = x, y

    def method(self, z):
        """A method whose z is documented.

        Parameters
        ----------
        z
            The argument.
        """

    def _private(self, w):
        pass


class Documented:
    """Its constructor's parameter is named in ``__init__``'s docstring."""

    def __init__(self, v):
        """Builds it.

        Parameters
        ----------
        v
            The value.
        """
'''


@pytest.fixture(scope="module")
def fake(tmp_path_factory):
    root = tmp_path_factory.mktemp("fakepkg")
    (root / "fakepkg").mkdir()
    (root / "fakepkg" / "__init__.py").write_text(textwrap.dedent(FAKE), encoding="utf-8")
    return root, griffe.load("fakepkg", search_paths=[root], docstring_parser="numpy")


def test_undocumented_parameters_are_named(checker, fake):
    _, package = fake
    assert checker.undocumented_parameters(package["documented"]) == []
    assert checker.undocumented_parameters(package["half_documented"]) == ["b", "c"]
    assert checker.undocumented_parameters(package["prose_only"]) == ["x"]
    assert checker.undocumented_parameters(package["Thing"]) == ["y"]
    assert checker.undocumented_parameters(package["Thing.method"]) == []
    assert checker.undocumented_parameters(package["Documented"]) == []


def test_a_missing_returns_section_is_found(checker, fake):
    _, package = fake
    assert checker.lacks_returns(package["returns_undocumented"])
    assert not checker.lacks_returns(package["returns_documented"])
    assert not checker.lacks_returns(package["documented"])  # unannotated: not judged
    assert not checker.lacks_returns(package["Thing.method"])


def test_roles_are_found_in_docstrings_and_pages(checker):
    assert checker.roles_in("See :class:`Thing` and :py:func:`~pkg.f`.") == [
        ":class:`Thing`",
        ":py:func:`~pkg.f`",
    ]
    assert checker.roles_in("See [`Thing`][pkg.Thing] and ``f``.") == []
    page = "<p>See :class:<code>Thing</code> and <a href='#x'><code>f</code></a>.</p>"
    assert checker.roles_in_html(page) == [":class:Thing"]
    assert checker.roles_in_html("<p>a ratio 3:2, <code>x</code></p>") == []


def test_the_whole_check_fails_on_a_fake_site(checker, fake, tmp_path, capsys):
    root, _ = fake
    site = tmp_path / "site"
    (site / "api").mkdir(parents=True)
    headings = "".join(
        f'<h2 id="fakepkg.{name}" class="doc doc-heading">{name}</h2>'
        for name in ("documented", "half_documented", "Thing")
    )
    (site / "api" / "index.html").write_text(
        f'<h1 id="fakepkg" class="doc doc-heading">fakepkg</h1>{headings}'
        "<p>left over: :meth:<code>Thing.method</code></p>",
        encoding="utf-8",
    )
    argv = ["--site", str(site), "--src", str(root), "--package", "fakepkg"]
    assert checker.main(argv) == 1
    report = capsys.readouterr().err
    assert "api/index.html: :meth:Thing.method" in report
    assert "fakepkg.half_documented: parameters not in its Parameters section: b, c" in report
    assert "fakepkg.half_documented: Sphinx role :class:`Thing`" in report
    assert "fakepkg.Thing: parameters not in its Parameters section: y" in report
    assert "fakepkg.documented:" not in report
    assert "fakepkg.Thing.method:" not in report
    # Not rendered themselves, but public functions of a rendered module: checked too.
    assert "fakepkg.prose_only: parameters not in its Parameters section: x" in report
    assert "fakepkg.no_docstring: public function without a docstring" in report
    assert "fakepkg.returns_undocumented: returns int but has no Returns section" in report
    assert "fakepkg.returns_documented:" not in report
    assert "_private" not in report
    assert "fakepkg.LIMIT: exported but not rendered" in report
    assert "fakepkg.Thing: exported but not rendered" not in report


def test_a_site_without_the_package_fails(checker, fake, tmp_path):
    root, _ = fake
    (tmp_path / "index.html").write_text("<p>nothing rendered</p>", encoding="utf-8")
    argv = ["--site", str(tmp_path), "--src", str(root), "--package", "fakepkg"]
    assert checker.main(argv) == 1
