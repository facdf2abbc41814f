"""Every scenario parameter as the core declares it once (``fsapio-core``'s
``scenario/parameters/table.rs``, bound as ``_fsapio.PARAMETERS``): the name lists, the
defaults of the keyword arguments that mirror a parameter, and what
[`fsapio.Scenario.with_parameters`][fsapio.Scenario.with_parameters] and the sweeps accept. A
parameter added to the table appears here without an edit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, cast

from fsapio import _fsapio

#: What a parameter holds.
Kind = Literal["real", "count", "flag", "choice"]


@dataclass(frozen=True)
class Parameter:
    """One scenario parameter, as ``fsapio-core`` declares it.

    Parameters
    ----------
    name
        The dotted name, ``section.key`` (``"filter.margin"``; a scenario file's ``[filter]
        margin``).
    kind
        ``"real"`` (a float), ``"count"`` (an int ≥ 0), ``"flag"`` (a bool) or ``"choice"`` (a str,
        one of ``values``).
    default
        The default (the paper's value, or fsapio's where the paper gives none); None for a count
        whose 0 means none (``none``).
    unit
        The unit (``"m"``, ``"s"``, ``"m/s²"``, …); empty for a pure number.
    doc
        What it is, in one line.
    range
        The interval a number must lie in (``"> 0"``, ``"(0, 100]"``, ``"[0, 1]"``); empty for flags
        and choices.
    values
        A choice's allowed values; empty for the others.
    none
        What 0 means for a count that allows none (``"no cap"``); None otherwise.
    in_file
        Whether scenario files hold it in its ``[section]`` (``guidance.cruise_speed`` is per group
        instead).
    """

    name: str
    kind: Kind
    default: float | int | bool | str | None
    unit: str
    doc: str
    range: str
    values: tuple[str, ...]
    none: str | None
    in_file: bool

    @property
    def section(self) -> str:
        """The section, before the dot (``"filter"``)."""
        return self.name.split(".", 1)[0]

    @property
    def key(self) -> str:
        """The key within the section, after the dot (``"margin"``)."""
        return self.name.split(".", 1)[1]


def _parameter(row: tuple[object, ...]) -> Parameter:
    name, kind, default, unit, doc, range_, values, none, in_file = row
    if none is not None and default == 0:
        default = None
    return Parameter(
        name=cast(str, name),
        kind=cast(Kind, kind),
        default=cast("float | int | bool | str | None", default),
        unit=cast(str, unit),
        doc=cast(str, doc),
        range=cast(str, range_),
        values=tuple(cast("list[str]", values)),
        none=cast("str | None", none),
        in_file=cast(bool, in_file),
    )


PARAMETERS: dict[str, Parameter] = {row[0]: _parameter(row) for row in _fsapio.PARAMETERS}
"""Every scenario parameter by dotted name, in the core's order (sections sim, safety,
apf, metrics, guidance, optimiser, filter): kind, default, unit, range and meaning
(``docs/scenario-format.md`` lists them)."""

PARAMETER_NAMES: tuple[str, ...] = tuple(n for n, p in PARAMETERS.items() if p.kind != "choice")
"""Every numeric scenario parameter's dotted name (``"apf.k_r"``, ``"sim.duration"``, …),
as accepted by [`fsapio.Scenario.with_parameters`][fsapio.Scenario.with_parameters]; units in
[`PARAMETERS`][fsapio.PARAMETERS]."""

CHOICE_NAMES: tuple[str, ...] = tuple(n for n, p in PARAMETERS.items() if p.kind == "choice")
"""The dotted names of the named-choice (str-valued) parameters."""

CHOICE_VALUES: dict[str, tuple[str, ...]] = {n: PARAMETERS[n].values for n in CHOICE_NAMES}
"""The allowed values of every named choice."""


def _of_kind(name: str, kind: Kind) -> Parameter:
    parameter = PARAMETERS[name]
    if parameter.kind != kind:  # a programming error of fsapio itself
        raise TypeError(f"{name} is a {parameter.kind}, not a {kind}")
    return parameter


def default_real(name: str) -> float:
    """The default of the real parameter ``name``."""
    return cast(float, _of_kind(name, "real").default)


def default_count(name: str) -> int | None:
    """The default of the count ``name`` (None: none, for a count that allows it)."""
    return cast("int | None", _of_kind(name, "count").default)


def default_choice(name: str) -> str:
    """The default of the named choice ``name``."""
    return cast(str, _of_kind(name, "choice").default)
