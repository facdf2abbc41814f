"""The text of a [`Comparison`][fsapio.Comparison]: the metrics' labels and units, the
terminal table (metrics as rows with their units, controllers as columns, no line
wider than asked) and the Markdown of the paper's Table 3 layout, with the notes both
share: the frame, what each missing interval means, p-values at their floor for n, and
Holm's adjustment. (``fsapio.comparison`` re-exports the labels and units.)"""

from __future__ import annotations

import math
import re
import textwrap
from typing import TYPE_CHECKING

from fsapio._fsapio import InvalidArgumentError
from fsapio.statistics import Interval, PairedTest, format_p, min_bootstrap_runs

if TYPE_CHECKING:
    from fsapio.comparison import Comparison

TABLE3_METRICS: tuple[tuple[str, str], ...] = (
    ("approach_rate", "Approach rate (m/s)"),
    ("potential_energy", "Local potential energy"),
    ("max_repulsive_force", "Max repulsive force"),
    ("weighted_degree", "Weighted degree (1/m)"),
    ("strength", "Average strength (1/m)"),
    ("clustering", "Clustering"),
    ("safety_score", "Safety score"),
    ("conflicts", "Conflicts"),
    ("collisions", "Collisions"),
    ("min_separation", "Min separation (m)"),
    ("arrival_time", "Arrival time (s)"),
    ("formation_error", "Formation error (m)"),
)
"""The columns of [`Comparison.to_markdown`][fsapio.Comparison.to_markdown], as ``(metric, label)``
pairs: the paper's Table 3, then the rest; the labels carry the units."""

METRIC_UNITS: dict[str, str] = {
    "algebraic_connectivity": "1",
    "altitude_excursion": "m",
    "approach_rate": "m/s",
    "arrival_time": "s",
    "arrived_fraction": "share",
    "clustering": "0-1",
    "collisions": "count",
    "conflicts": "count",
    "drone_conflicts": "count",
    "filter_active": "share",
    "filter_infeasible": "share",
    "filter_inside": "share",
    "formation_error": "m",
    "horizontal_collisions": "count",
    "max_repulsive_force": "k_r/m^3",
    "min_horizontal_separation": "m",
    "min_obstacle_clearance": "m",
    "min_separation": "m",
    "min_vertical_separation": "m",
    "obstacle_conflicts": "count",
    "order": "-1..1",
    "path_length": "m",
    "perceived_high_risk_missed": "share",
    "perceived_min_separation": "m",
    "perceived_unseen": "share",
    "perceived_zone_mismatch": "share",
    "potential_energy": "1/m^2",
    "safety": "share",
    "safety_score": "0-1",
    "stalled": "drones",
    "strength": "1/m",
    "union": "share",
    "weighted_degree": "1/m",
    "zone_alert": "share",
    "zone_high_risk": "share",
    "zone_safe": "share",
}
"""The unit of every metric of a run (docs/method.md §1 and §6): ``count`` of
events, ``share`` of drone-steps, drones or samples in [0, 1], ``1`` dimensionless;
``k_r`` is the repulsion gain ``apf.k_rep``."""


def metric_unit(metric: str) -> str:
    """The unit of ``metric`` (``METRIC_UNITS``; ``""`` for a name it does not
    list)."""
    return METRIC_UNITS.get(metric, "")


#: Two spaces between the columns of the terminal table.
GAP = "  "

#: The narrowest terminal table: the metric and unit columns (about 40 characters)
#: beside the widest cell (a paired difference and its interval, under 30).
MIN_WIDTH = 72

#: What each note of a missing interval means
#: ([`fsapio.statistics.Interval.note`][fsapio.statistics.Interval.note]).
NOTE_MEANINGS = {
    "no runs": "no run reported the metric",
    "1 run": "one run has no interval",
    "no spread": "every run gave the same value (e.g. 0 conflicts in each): no interval, "
    "not an interval of width 0",
}


def _label(comparison: Comparison) -> dict[str, str]:
    # "Approach rate (m/s)" -> "Approach rate": the unit has its own column
    return {m: re.sub(r"\s*\([^)]*\)$", "", label) for m, label in TABLE3_METRICS}


def _metrics(comparison: Comparison) -> list[str]:
    shared = set.intersection(*(set(s) for s in comparison.intervals.values()))
    return [m for m, _ in TABLE3_METRICS if m in shared]


def _exponent(values: list[float]) -> int:
    """The power of ten (a multiple of 3) a row is shown in: 0 unless its largest
    magnitude is below 0.01 or at least 10⁵."""
    finite = [abs(v) for v in values if math.isfinite(v)]
    largest = max(finite, default=0.0)
    if largest == 0.0 or 1e-2 <= largest < 1e5:
        return 0
    return 3 * math.floor(math.log10(largest) / 3)


def _number(value: float, exponent: int, signed: bool = False) -> str:
    """At most three significant digits (integers from 1 000 on; trailing zeros
    dropped), in units of 10^exponent."""
    if not math.isfinite(value):
        return "n/a"
    scaled = value / 10.0**exponent
    if scaled == 0.0:
        return "+0" if signed else "0"
    decimals = min(max(0, 2 - math.floor(math.log10(abs(scaled)))), 6)
    text = f"{scaled:+.{decimals}f}" if signed else f"{scaled:.{decimals}f}"
    if "." in text:  # 3.00 -> 3, 2.50 -> 2.5
        text = text.rstrip("0").rstrip(".")
    if float(text) == 0.0:
        return "+0" if signed else "0"
    return text


def _interval_cell(found: Interval, exponent: int) -> str:
    mean = _number(found.mean, exponent)
    if not found.defined:
        return f"{mean} ({found.note or 'n/a'})"
    return f"{mean} [{_number(found.low, exponent)}, {_number(found.high, exponent)}]"


def _difference_cell(test: PairedTest, exponent: int) -> str:
    difference = _number(test.difference, exponent, signed=True)
    if math.isnan(test.low) or math.isnan(test.high):
        return f"{difference} ({test.note or 'n/a'})"
    low, high = _number(test.low, exponent, True), _number(test.high, exponent, True)
    return f"{difference} [{low}, {high}]"


def _p_cell(test: PairedTest) -> str:
    if math.isnan(test.p_value):
        return "no pair differs"
    mark = "*" if test.at_floor else ""
    return f"{format_p(test.p_value)}{mark} ({format_p(test.p_holm)})"


def _unit(metric: str, exponent: int) -> str:
    unit = metric_unit(metric) or "-"
    return unit if exponent == 0 else f"{unit} x1e{exponent}"


def _blocks(left: list[list[str]], groups: list[list[list[str]]], width: int) -> list[str]:
    """The table: ``left`` (rows of the fixed columns, header first) beside as many of
    the column ``groups`` (each column a header then one cell per row; a group's
    columns stay together) as fit in ``width``; the rest in further blocks below, each
    repeating the fixed columns."""
    left_widths = [max(len(row[k]) for row in left) for k in range(len(left[0]))]
    left_width = sum(left_widths) + len(GAP) * len(left_widths)
    # a group too wide beside the fixed columns is split into its columns
    groups = [
        part
        for group in groups
        for part in (
            [group]
            if left_width + sum(max(map(len, c)) + len(GAP) for c in group) - len(GAP) <= width
            else [[column] for column in group]
        )
    ]
    widths = [[max(len(cell) for cell in column) for column in group] for group in groups]
    spans = [sum(w) + len(GAP) * len(w) for w in widths]
    lines: list[str] = []
    start = 0
    while start < len(groups):
        stop, used = start, left_width
        while stop < len(groups) and (stop == start or used + spans[stop] - len(GAP) <= width):
            used += spans[stop]
            stop += 1
        if lines:
            lines.append("")
        for r, fixed in enumerate(left):
            cells = [cell.ljust(w) for cell, w in zip(fixed, left_widths, strict=True)]
            for g in range(start, stop):
                cells += [
                    column[r].ljust(w) for column, w in zip(groups[g], widths[g], strict=True)
                ]
            lines.append(GAP.join(cells).rstrip())
        start = stop
    return lines


def _wrapped(text: str, width: int) -> list[str]:
    return textwrap.wrap(text, width, break_on_hyphens=False, subsequent_indent="  ")


def notes(comparison: Comparison) -> list[str]:
    """The sentences below the tables: what each missing interval means, the floor of
    the p-values at these n, Holm's family (only those that apply)."""
    seen = {i.note for stats in comparison.intervals.values() for i in stats.values()}
    seen |= {t.note for tests in comparison.paired.values() for t in tests.values()}
    found: list[str] = []
    for note in ("no runs", "1 run", "no spread"):
        if note in seen:
            found.append(f"({note}): {NOTE_MEANINGS[note]}.")
    least = min_bootstrap_runs(comparison.confidence)
    if f"n < {least}" in seen:
        found.append(
            f"(n < {least}): too few runs for a {round(100 * comparison.confidence)}% "
            "bootstrap interval: it cannot leave the runs' own range, which holds the "
            f"median with probability 1 - 2^(1-n) only (at n = 2 it is the range of the two "
            "runs); --interval t gives one, or more runs."
        )
    if comparison.paired:
        tests = [t for tests in comparison.paired.values() for t in tests.values()]
        n = max(t.n for t in tests)
        family = max(len(t) for t in comparison.paired.values())
        found.append(
            f"p: two-sided Wilcoxon signed-rank on the paired runs; in parentheses Holm's "
            f"adjustment across the {family} metrics of each controller."
        )
        if any(t.at_floor for t in tests):
            found.append(
                f"*: at its floor, the smallest p these runs can give (every difference one "
                f"way): 2/2^n for n non-zero differences, {format_p(2.0 / 2**n)} at n = {n}; "
                "more runs, not a larger effect, would lower it."
            )
        alpha = 1.0 - comparison.confidence
        if any(t.p_floor > alpha for t in tests if not math.isnan(t.p_floor)):
            found.append(
                f"With {math.ceil(math.log2(2.0 / alpha)) - 1} or fewer non-zero differences "
                f"no p-value can fall below {alpha:g}."
            )
    return found


def terminal_text(comparison: Comparison, width: int = 100) -> str:
    """[`Comparison.to_text`][fsapio.Comparison.to_text]."""
    if isinstance(width, bool) or not isinstance(width, int) or width < MIN_WIDTH:
        raise InvalidArgumentError(f"width must be an int >= {MIN_WIDTH}; got {width!r}")
    labels = _label(comparison)
    metrics = _metrics(comparison)
    first, last = comparison.seed, comparison.seed + comparison.runs - 1
    seeds = f"seed {first}" if first == last else f"seeds {first}-{last}"
    lines = _wrapped(
        f"{comparison.scenario}: {comparison.runs} run{'s' if comparison.runs != 1 else ''} "
        f"per controller ({seeds}); "
        f"mean [{comparison.interval_label}]",
        width,
    )
    lines += _wrapped(comparison.frame_label, width)
    exponents = {
        m: _exponent(
            [
                v
                for c in comparison.controllers
                for v in (
                    comparison.intervals[c][m].mean,
                    comparison.intervals[c][m].low,
                    comparison.intervals[c][m].high,
                )
            ]
        )
        for m in metrics
    }
    left = [["metric", "unit"]] + [[labels[m], _unit(m, exponents[m])] for m in metrics]
    groups = [
        [[c] + [_interval_cell(comparison.intervals[c][m], exponents[m]) for m in metrics]]
        for c in comparison.controllers
    ]
    lines += ["", *_blocks(left, groups, width)]
    if comparison.paired:
        title = (
            f"Paired against {comparison.baseline} on the {comparison.runs} shared seeds: "
            f"mean difference (controller - {comparison.baseline}) "
            f"[{comparison.interval_label}]; p (Holm)"
        )
        lines += ["", *_wrapped(title, width)]
        differences = {
            m: _exponent(
                [
                    v
                    for tests in comparison.paired.values()
                    for v in (tests[m].difference, tests[m].low, tests[m].high)
                ]
            )
            for m in metrics
        }
        left = [["metric", "unit"]] + [[labels[m], _unit(m, differences[m])] for m in metrics]
        groups = [
            [
                [f"{c} - {comparison.baseline}"]
                + [_difference_cell(tests[m], differences[m]) for m in metrics],
                ["p (Holm)"] + [_p_cell(tests[m]) for m in metrics],
            ]
            for c, tests in comparison.paired.items()
        ]
        lines += ["", *_blocks(left, groups, width)]
    found = notes(comparison)
    if found:
        lines.append("")
        for note in found:
            lines += _wrapped(note, width)
    return "\n".join(lines) + "\n"


def markdown_text(comparison: Comparison) -> str:
    """[`Comparison.to_markdown`][fsapio.Comparison.to_markdown]."""
    header = "| Method | " + " | ".join(label for _, label in TABLE3_METRICS) + " |"
    rule = "|---|" + "---|" * len(TABLE3_METRICS)
    rows = [header, rule]
    for controller in comparison.controllers:
        cells = [comparison.intervals[controller][m].format() for m, _ in TABLE3_METRICS]
        rows.append(f"| {controller} | " + " | ".join(cells) + " |")
    text = "\n".join(rows) + "\n"
    if comparison.baseline is not None and comparison.paired:
        rows = [
            "",
            f"Paired against {comparison.baseline} on the {comparison.runs} shared seeds: mean "
            f"difference (controller − {comparison.baseline}) [{comparison.interval_label}]; "
            "p = two-sided Wilcoxon signed-rank, in parentheses adjusted by Holm's method "
            "across the metrics.",
            "",
            header,
            rule,
        ]
        for controller, tests in comparison.paired.items():
            cells = [_markdown_paired_cell(tests[m]) for m, _ in TABLE3_METRICS]
            rows.append(f"| {controller} | " + " | ".join(cells) + " |")
        text += "\n".join(rows) + "\n"
    text += "\n" + comparison.frame_label + "\n"
    for note in notes(comparison):
        text += f"\n{note}\n"
    return text


def _markdown_paired_cell(test: PairedTest) -> str:
    if math.isnan(test.low) or math.isnan(test.high):
        cell = f"{test.difference:+.3g} ({test.note or 'n/a'})"
    else:
        cell = f"{test.difference:+.3g} [{test.low:+.3g}, {test.high:+.3g}]"
    if math.isnan(test.p_value):
        return f"{cell}, p n/a (no pair differs)"
    mark = "*" if test.at_floor else ""
    return f"{cell}, p {format_p(test.p_value)}{mark} ({format_p(test.p_holm)})"
