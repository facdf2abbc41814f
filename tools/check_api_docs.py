"""The API reference's own check, run by ``make docs`` after the site is built.

It fails (exit status 1, every problem listed) when

- a rendered page of ``site/`` still shows a Sphinx role (``:class:`X```, ``:func:`` …),
  which the numpy docstring style leaves as literal text instead of a link;
- a docstring of an object the API reference renders still holds such a role (caught
  here before it reaches a page that is not built);
- a function, method or class the reference renders has a signature parameter that its
  numpy ``Parameters`` (or ``Other Parameters``) section does not name (a class's
  parameters are its constructor's: named in the class docstring or in ``__init__``'s);
- a function or method (not a property) that is annotated to return something has no
  ``Returns`` (or ``Yields``) section;
- a public function or class of a rendered module or class has no docstring, which
  hides it from the reference (mkdocstrings skips objects without one);
- a name the package or a rendered module exports (``__all__``) is not rendered: a new
  public name needs its ``:::`` line in ``docs/api.md`` (and a docstring, or
  mkdocstrings leaves it out).

The rendered objects are read from the built pages themselves (every mkdocstrings
heading carries its object's path as its ``id``), so the check covers exactly what
``docs/api.md`` renders, whatever its ``:::`` directives and options say.

    python tools/check_api_docs.py [--site site] [--src python] [--package fsapio]
"""

from __future__ import annotations

import argparse
import html
import logging
import re
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path

import griffe

# A Sphinx role as written in a docstring (``:py:class:`X```, ``:func:`~a.b```).
ROLE = re.compile(
    r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj|const|ref|term|doc|any|type):`"
)
# The same role after Markdown rendering: the backquoted target became <code>.
RENDERED_ROLE = re.compile(
    r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj|const|ref|term|doc|any|type):"
    r"(?:<code>|`)"
)
# mkdocstrings headings: <h2 id="fsapio.simulate" class="doc doc-heading">.
HEADING_ID = re.compile(r'<h\d\s+id="([A-Za-z_][\w.]*)"\s+class="doc doc-heading"')
# Parameters that are never documented: the bound instance or class.
IMPLICIT = frozenset({"self", "cls"})


def documented_names(docstring: griffe.Docstring | None) -> set[str]:
    """The parameter names a numpy docstring's ``Parameters`` and ``Other Parameters``
    sections name (``*args`` and ``args`` alike; ``a, b : float`` names both)."""
    if docstring is None:
        return set()
    names: set[str] = set()
    for section in docstring.parse("numpy"):
        if section.kind in (
            griffe.DocstringSectionKind.parameters,
            griffe.DocstringSectionKind.other_parameters,
        ):
            for parameter in section.value:
                for name in parameter.name.split(","):
                    names.add(name.strip().lstrip("*"))
    return names


def signature_parameters(obj: griffe.Object) -> list[str]:
    """The parameters a caller passes: a function's, or a class's constructor's (its
    ``__init__``, or the fields of a dataclass), without ``self`` / ``cls``."""
    try:
        parameters = obj.parameters  # type: ignore[attr-defined]
    except (AttributeError, ValueError):
        return []
    return [p.name for p in parameters if p.name not in IMPLICIT]


def undocumented_parameters(obj: griffe.Object) -> list[str]:
    """The signature parameters of ``obj`` (a function or a class) that its numpy
    docstring does not name; a class may name its constructor's in its own docstring or
    in ``__init__``'s."""
    if not (obj.is_function or obj.is_class):
        return []
    names = documented_names(obj.docstring)
    if obj.is_class and "__init__" in obj.members:
        names |= documented_names(obj.members["__init__"].docstring)
    return [name for name in signature_parameters(obj) if name not in names]


def lacks_returns(obj: griffe.Object) -> bool:
    """Whether ``obj`` is a function or method (not a property) annotated to return
    something other than None whose numpy docstring has no ``Returns`` or ``Yields``
    section. An unannotated return is not judged."""
    if not obj.is_function or "property" in obj.labels or obj.docstring is None:
        return False
    returns = obj.returns  # type: ignore[attr-defined]
    if returns is None or str(returns) in ("None", "NoReturn", "Never"):
        return False
    kinds = {section.kind for section in obj.docstring.parse("numpy")}
    return not kinds & {griffe.DocstringSectionKind.returns, griffe.DocstringSectionKind.yields}


def roles_in(text: str) -> list[str]:
    """Every Sphinx role left in ``text`` (a docstring), as written."""
    return [
        match.group(0) + text[match.end() :].split("`", 1)[0] + "`" for match in ROLE.finditer(text)
    ]


def _own_members(obj: griffe.Object) -> Iterator[griffe.Object]:
    """The public functions and classes defined in a module or class (not imported)."""
    for name, member in obj.members.items():
        if name.startswith("_") or member.is_alias:
            continue
        if member.is_function or member.is_class:
            yield member


def _resolve(package: griffe.Module, path: str) -> griffe.Object | None:
    try:
        obj = package.modules_collection[path] if path != package.path else package
    except KeyError:
        return None
    try:
        return obj.final_target if obj.is_alias else obj
    except griffe.AliasResolutionError:
        return None


def unrendered_exports(module: griffe.Module, rendered: set[str]) -> list[str]:
    """The public names in ``module``'s ``__all__`` whose ``module.name`` path is not
    among the ``rendered`` paths (a module without ``__all__`` exports nothing)."""
    names = [e if isinstance(e, str) else e.name for e in (module.exports or ())]
    return [
        f"{module.path}.{name}"
        for name in names
        if not name.startswith("_") and f"{module.path}.{name}" not in rendered
    ]


def rendered_paths(site: Path) -> list[str]:
    """The paths of the objects the built API pages render, in page order."""
    seen: dict[str, None] = {}
    for page in sorted(site.rglob("*.html")):
        for match in HEADING_ID.finditer(page.read_text(encoding="utf-8")):
            seen.setdefault(match.group(1), None)
    return list(seen)


def roles_in_html(text: str) -> list[str]:
    """Every Sphinx role left visible in a built page's HTML, as the reader sees it."""
    roles = []
    for match in RENDERED_ROLE.finditer(text):
        shown = re.sub(r"<[^>]+>", "", text[match.start() : match.end() + 120])
        roles.append(html.unescape(shown).split()[0])
    return roles


def rendered_roles(site: Path) -> list[str]:
    """``page: role`` for every Sphinx role still visible on a built page."""
    return [
        f"{page.relative_to(site)}: {role}"
        for page in sorted(site.rglob("*.html"))
        for role in roles_in_html(page.read_text(encoding="utf-8"))
    ]


def check_objects(objects: Iterable[griffe.Object]) -> list[str]:
    """The problems of the rendered objects ``objects`` (and of the public functions and
    classes their modules and classes define): roles, undocumented parameters, missing
    docstrings. One line each, ``path: problem``."""
    problems: list[str] = []
    done: set[str] = set()

    def visit(obj: griffe.Object, rendered: bool) -> None:
        if obj.path in done:
            return
        done.add(obj.path)
        if obj.docstring is None:
            if not rendered and (obj.is_function or obj.is_class):
                hidden = "without a docstring (hidden from the reference)"
                problems.append(f"{obj.path}: public {obj.kind.value} {hidden}")
            return
        for role in roles_in(obj.docstring.value):
            problems.append(
                f"{obj.path}: Sphinx role {role} (write [`name`][fsapio.path] or `name`)"
            )
        if lacks_returns(obj):
            problems.append(f"{obj.path}: returns {obj.returns} but has no Returns section")
        missing = undocumented_parameters(obj)
        if missing:
            problems.append(
                f"{obj.path}: parameters not in its Parameters section: {', '.join(missing)}"
            )
        if obj.is_module or obj.is_class:
            for member in _own_members(obj):
                visit(member, rendered=False)
            if obj.is_class:
                for name, member in obj.members.items():
                    if (
                        member.is_attribute
                        and not name.startswith("_")
                        and member.docstring is not None
                    ):
                        for role in roles_in(member.docstring.value):
                            problems.append(f"{member.path}: Sphinx role {role}")

    for obj in objects:
        visit(obj, rendered=True)
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", type=Path, default=Path("site"))
    parser.add_argument("--src", type=Path, default=Path("python"))
    parser.add_argument("--package", default="fsapio")
    args = parser.parse_args(argv)

    logging.getLogger("griffe").setLevel(logging.ERROR)  # mkdocs already reported those
    package = griffe.load(args.package, search_paths=[args.src], docstring_parser="numpy")
    assert isinstance(package, griffe.Module)
    paths = [path for path in rendered_paths(args.site) if path.split(".")[0] == args.package]
    if not paths:
        print(
            f"check_api_docs: no rendered {args.package} object under {args.site}/", file=sys.stderr
        )
        return 1
    objects = []
    problems = rendered_roles(args.site)
    for path in paths:
        obj = _resolve(package, path)
        if obj is None:
            problems.append(f"{path}: rendered but not found by griffe in {args.src}/")
        else:
            objects.append(obj)
    problems += check_objects(objects)
    rendered = set(paths)
    for module in [package, *(obj for obj in objects if obj.is_module and obj is not package)]:
        for path in unrendered_exports(module, rendered):
            problems.append(f"{path}: exported but not rendered (no ::: line, or no docstring)")
    if problems:
        print(f"check_api_docs: {len(problems)} problem(s) in the API reference:", file=sys.stderr)
        for problem in problems:
            print(f"  {problem}", file=sys.stderr)
        return 1
    print(
        f"check_api_docs: {len(paths)} rendered objects, no role left, every parameter and "
        "return value documented, every export rendered"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
