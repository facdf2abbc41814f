"""A sweep's summary, rebuilt from its output directory alone:
[`write_summary`][fsapio.sweeps.summary.write_summary].

Per grid point and controller, every kept metric's mean and 95% confidence interval
over the seeds (BCa bootstrap by default, Student t with ``interval="t"``; no interval
for a single seed or a sample without spread: [`fsapio.statistics`][fsapio.statistics]), and, with a
``baseline`` controller, every other controller paired with it seed by seed at the
same point (mean difference with its CI, Wilcoxon signed-rank p-value). Written to
``DIR/summary/summary.csv`` (long form: one row per point, controller and metric) and
``summary.md`` (one row per point and controller, ``mean [low, high]`` cells), and one
line plot per chosen metric (``plot`` in the sweep file) and swept name:
``summary/plots/METRIC-vs-NAME.png``, the mean against the swept value with its CI
band, one line per controller, one panel per combination of the other swept names'
values. Without swept names a plot shows each controller's mean and CI. Every file is
written atomically.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fsapio._atomic import atomic_open, atomic_path
from fsapio._fsapio import InvalidArgumentError
from fsapio._uninterrupted import uninterrupted
from fsapio.statistics import INTERVAL_METHODS, PairedTest, format_p, mean_interval, paired
from fsapio.sweeps.store import load_results


def summarize(
    meta: Mapping[str, Any],
    rows: Sequence[Mapping[str, Any]],
    interval: str = "bca",
    baseline: str | None = None,
) -> list[dict[str, Any]]:
    """One record per (point, controller) present in ``rows``, in run order.

    Parameters
    ----------
    meta
        The sweep's metadata (``out/sweep.json``).
    rows
        The sweep's rows.
    interval
        The interval method (``"bca"``, ``"percentile"`` or ``"t"``).
    baseline
        A controller the others are paired against, or None.

    Returns
    -------
    list of dict
        ``point``, the swept values, ``controller``, ``n``, ``stats``
        ``{metric: Interval}`` and, with ``baseline``, ``paired`` ``{metric: PairedTest}``
        on the seeds both flew at that point (empty for the baseline itself).
    """
    spec = meta["spec"]
    if interval not in INTERVAL_METHODS:
        raise InvalidArgumentError(
            f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {interval!r}"
        )
    if baseline is not None and baseline not in spec["controllers"]:
        raise InvalidArgumentError(
            f"baseline {baseline!r} is not a controller of this sweep "
            f"({', '.join(spec['controllers'])})"
        )
    groups: dict[tuple[int, str], list[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["point"], row["controller"]), []).append(row)
    order = {c: k for k, c in enumerate(spec["controllers"])}
    records = []
    for (point, controller), members in sorted(
        groups.items(), key=lambda g: (g[0][0], order[g[0][1]])
    ):
        tests: dict[str, PairedTest] = {}
        if baseline is not None and controller != baseline:
            reference = {r["seed"]: r for r in groups.get((point, baseline), [])}
            shared = [r for r in members if r["seed"] in reference]
            if shared:
                tests = {
                    m: paired(
                        [r[m] for r in shared], [reference[r["seed"]][m] for r in shared], interval
                    )
                    for m in spec["metrics"]
                }
        records.append(
            {
                "point": point,
                "values": {name: members[0][name] for name in spec["swept"]},
                "controller": controller,
                "n": len(members),
                "stats": {
                    m: mean_interval([r[m] for r in members], interval) for m in spec["metrics"]
                },
                "paired": tests,
            }
        )
    return records


def _value(value: object) -> str:
    """A swept value for a legend: ``true``/``false``, a named choice's str as it is,
    or the number in ``g`` form."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return value
    return f"{value:g}"


_INTERVAL_NAMES = {"bca": "BCa bootstrap", "percentile": "percentile bootstrap", "t": "Student t"}


def _paired_cell(test: PairedTest) -> str:
    if math.isnan(test.low):
        return f"{test.difference:+.3g} (n/a), p {format_p(test.p_value)}"
    return f"{test.difference:+.3g} [{test.low:+.3g}, {test.high:+.3g}], p {format_p(test.p_value)}"


def to_markdown(meta: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a markdown table (``n/a`` where a sample has no interval), and with a
    baseline a second table of the paired differences.

    Parameters
    ----------
    meta
        The sweep's metadata.
    records
        From [`summarize`][fsapio.sweeps.summary.summarize].

    Returns
    -------
    str
        The markdown.
    """
    spec = meta["spec"]
    total = meta["total"]
    done = sum(r["n"] for r in records)
    method = next((s.method for r in records for s in r["stats"].values()), "bca")
    head = [
        f"# Sweep {meta['source']} ({spec['scenario']})",
        "",
        f"{done} of {total} runs; mean [95% CI, {_INTERVAL_NAMES[method]}] over seeds; "
        f"fixed: {', '.join(f'{k} = {v!r}' for k, v in spec['fixed'].items()) or 'nothing'}.",
        "",
    ]
    names = [*spec["swept"], "controller", "n", *spec["metrics"]]
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for record in records:
        cells = [repr(record["values"][k]) for k in spec["swept"]]
        cells += [record["controller"], str(record["n"])]
        cells += [record["stats"][m].format() for m in spec["metrics"]]
        lines.append("| " + " | ".join(cells) + " |")
    compared = [r for r in records if r["paired"]]
    if compared:
        lines += [
            "",
            "Paired against the baseline seed by seed: mean difference (controller − "
            f"baseline) [95% CI, {_INTERVAL_NAMES[method]}]; p = two-sided Wilcoxon signed-rank.",
            "",
            "| " + " | ".join([*spec["swept"], "controller", "n", *spec["metrics"]]) + " |",
            "|" + "---|" * len(names),
        ]
        for record in compared:
            cells = [repr(record["values"][k]) for k in spec["swept"]]
            first = next(iter(record["paired"].values()))
            cells += [record["controller"], str(first.n)]
            cells += [_paired_cell(record["paired"][m]) for m in spec["metrics"]]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(head + lines) + "\n"


def _write_csv(path: Path, meta: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> None:
    spec = meta["spec"]
    with atomic_open(path) as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["point", *spec["swept"], "controller", "metric", "n", "mean", "low", "high",
             "interval", "difference", "difference_low", "difference_high", "p_value"]
        )  # fmt: skip
        for record in records:
            for metric in spec["metrics"]:
                found = record["stats"][metric]
                test = record["paired"].get(metric)
                pair = (
                    [test.difference, test.low, test.high, test.p_value]
                    if test is not None
                    else [math.nan] * 4
                )
                writer.writerow(
                    [
                        record["point"],
                        *[record["values"][k] for k in spec["swept"]],
                        record["controller"],
                        metric,
                        record["n"],
                        repr(found.mean),
                        repr(found.low),
                        repr(found.high),
                        found.method,
                        *map(repr, pair),
                    ]
                )


def _plot(
    path: Path,
    metric: str,
    swept: str | None,
    spec: Mapping[str, Any],
    records: Sequence[Mapping[str, Any]],
) -> None:
    """One figure: ``metric`` against ``swept``, a line and CI band per controller,
    one panel per combination of the other swept values (small multiples, shared y)."""
    with uninterrupted():  # see fsapio._uninterrupted
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

    colours = {c: f"C{k % 10}" for k, c in enumerate(spec["controllers"])}
    title = f"{metric} (mean, 95% CI) — {spec['scenario']}"
    if swept is None:
        figure = Figure(figsize=(6.4, 4.0), layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.add_subplot()
        x = np.arange(len(records))
        means = np.array([r["stats"][metric].mean for r in records])
        bounds = np.array([(r["stats"][metric].low, r["stats"][metric].high) for r in records])
        errors = np.nan_to_num(np.clip(np.abs(bounds - means[:, None]), 0.0, None)).T
        for k, record in enumerate(records):
            axes.errorbar(
                x[k],
                means[k],
                yerr=errors[:, k : k + 1],
                fmt="o",
                capsize=4,
                color=colours[record["controller"]],
            )
        axes.set_xticks(x, [r["controller"] for r in records])
        axes.set_xlabel("controller")
        axes.set_ylabel(metric)
        axes.grid(alpha=0.3)
        figure.suptitle(title)
    else:
        others = [k for k in spec["swept"] if k != swept]
        panels: dict[tuple, list[Mapping[str, Any]]] = {}
        for record in records:
            panels.setdefault(tuple(record["values"][k] for k in others), []).append(record)
        columns = min(3, len(panels))
        rows = math.ceil(len(panels) / columns)
        figure = Figure(figsize=(1.0 + 4.4 * columns, 0.8 + 3.2 * rows), layout="constrained")
        FigureCanvasAgg(figure)
        grid = figure.subplots(rows, columns, sharey=True, squeeze=False)
        for axes in grid.flat[len(panels) :]:
            axes.set_visible(False)
        # A named choice (str values) is a categorical axis, in the order of the points.
        categories = list(dict.fromkeys(p[swept] for p in spec["points"]))
        categorical = any(isinstance(v, str) for v in categories)

        def position(value: Any) -> float:
            return float(categories.index(value)) if categorical else float(value)

        for axes, (key, members) in zip(grid.flat, panels.items(), strict=False):
            for controller in spec["controllers"]:
                line = sorted(
                    (r for r in members if r["controller"] == controller),
                    key=lambda r: position(r["values"][swept]),
                )
                if not line:
                    continue
                x = np.array([position(r["values"][swept]) for r in line], dtype=float)
                mean = np.array([r["stats"][metric].mean for r in line])
                low = np.array([r["stats"][metric].low for r in line])
                high = np.array([r["stats"][metric].high for r in line])
                colour = colours[controller]
                axes.plot(x, mean, marker="o", color=colour, label=controller)
                defined = ~(np.isnan(low) | np.isnan(high))
                axes.fill_between(x, low, high, where=defined, color=colour, alpha=0.2)
            if others:
                axes.set_title(
                    ", ".join(f"{k} = {_value(v)}" for k, v in zip(others, key, strict=True)),
                    fontsize="medium",
                )
            if categorical:
                axes.set_xticks(range(len(categories)), categories)
            axes.set_xlabel(swept)
            axes.grid(alpha=0.3)
        for axes in grid[:, 0]:
            axes.set_ylabel(metric)
        grid.flat[0].legend(fontsize="small")
        figure.suptitle(title)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format="png", dpi=100)


def write_summary(
    out: str | os.PathLike[str], interval: str = "bca", baseline: str | None = None
) -> list[Path]:
    """Writes ``out/summary`` from ``out``'s rows alone (see the module docs).

    Parameters
    ----------
    out
        A sweep's result folder.
    interval
        The interval method (``"bca"``, ``"percentile"`` or ``"t"``).
    baseline
        A controller the others are paired against, or None.

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out)
    meta, rows = load_results(out)
    records = summarize(meta, rows, interval, baseline)
    spec = meta["spec"]
    directory = out / "summary"
    written = [directory / "summary.md", directory / "summary.csv"]
    with atomic_open(written[0]) as handle:
        handle.write(to_markdown(meta, records))
    _write_csv(written[1], meta, records)
    if records:
        for metric in spec["plot"]:
            for swept in spec["swept"] or [None]:
                name = f"{metric}-vs-{swept}.png" if swept else f"{metric}.png"
                path = directory / "plots" / name
                _plot(path, metric, swept, spec, records)
                written.append(path)
    return written
