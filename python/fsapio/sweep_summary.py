"""A sweep's summary, rebuilt from its output directory alone: :func:`write_summary`.

Per grid point and controller, every kept metric's mean and 95% confidence half-width
over the seeds (Student t, ``t_{0.975, n−1} · s / √n``; NaN for a single seed), written
to ``DIR/summary/summary.csv`` (long form: one row per point, controller and metric)
and ``summary.md`` (one row per point and controller, ``mean ± ci95`` cells), and one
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
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from fsapio._atomic import atomic_open, atomic_path
from fsapio.comparison import t_critical
from fsapio.sweep_store import load_results


@cache
def _t(df: int) -> float:
    return t_critical(df)


def mean_ci95(values: Sequence[float]) -> tuple[float, float]:
    """The mean and the 95% Student-t half-width (NaN for fewer than 2 values)."""
    array = np.asarray(values, dtype=float)
    n = len(array)
    if n == 0:
        return math.nan, math.nan
    if n == 1:
        return float(array[0]), math.nan
    return float(array.mean()), float(_t(n - 1) * array.std(ddof=1) / math.sqrt(n))


def summarize(meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One record per (point, controller) present in ``rows``, in run order:
    ``point``, the swept values, ``controller``, ``n`` and ``{metric: (mean, ci95)}``."""
    spec = meta["spec"]
    groups: dict[tuple[int, str], list[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["point"], row["controller"]), []).append(row)
    order = {c: k for k, c in enumerate(spec["controllers"])}
    records = []
    for (point, controller), members in sorted(
        groups.items(), key=lambda g: (g[0][0], order[g[0][1]])
    ):
        records.append(
            {
                "point": point,
                "values": {name: members[0][name] for name in spec["swept"]},
                "controller": controller,
                "n": len(members),
                "stats": {m: mean_ci95([r[m] for r in members]) for m in spec["metrics"]},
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


def _cell(mean: float, ci: float) -> str:
    return f"{mean:.4g}" if math.isnan(ci) else f"{mean:.4g} ± {ci:.2g}"


def to_markdown(meta: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a markdown table."""
    spec = meta["spec"]
    total = meta["total"]
    done = sum(r["n"] for r in records)
    head = [
        f"# Sweep {meta['source']} ({spec['scenario']})",
        "",
        f"{done} of {total} runs; mean ± 95% CI (Student t) over seeds; "
        f"fixed: {', '.join(f'{k} = {v!r}' for k, v in spec['fixed'].items()) or 'nothing'}.",
        "",
    ]
    names = [*spec["swept"], "controller", "n", *spec["metrics"]]
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for record in records:
        cells = [repr(record["values"][k]) for k in spec["swept"]]
        cells += [record["controller"], str(record["n"])]
        cells += [_cell(*record["stats"][m]) for m in spec["metrics"]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(head + lines) + "\n"


def _write_csv(path: Path, meta: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> None:
    spec = meta["spec"]
    with atomic_open(path) as handle:
        writer = csv.writer(handle)
        writer.writerow(["point", *spec["swept"], "controller", "metric", "n", "mean", "ci95"])
        for record in records:
            for metric in spec["metrics"]:
                mean, ci = record["stats"][metric]
                writer.writerow(
                    [
                        record["point"],
                        *[record["values"][k] for k in spec["swept"]],
                        record["controller"],
                        metric,
                        record["n"],
                        repr(mean),
                        repr(ci),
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
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    colours = {c: f"C{k % 10}" for k, c in enumerate(spec["controllers"])}
    title = f"{metric} (mean, 95% CI) — {spec['scenario']}"
    if swept is None:
        figure = Figure(figsize=(6.4, 4.0), layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.add_subplot()
        x = np.arange(len(records))
        means = np.array([r["stats"][metric][0] for r in records])
        cis = np.nan_to_num(np.array([r["stats"][metric][1] for r in records]))
        for k, record in enumerate(records):
            axes.errorbar(
                x[k], means[k], yerr=cis[k], fmt="o", capsize=4, color=colours[record["controller"]]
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
                mean = np.array([r["stats"][metric][0] for r in line])
                ci = np.nan_to_num(np.array([r["stats"][metric][1] for r in line]))
                colour = colours[controller]
                axes.plot(x, mean, marker="o", color=colour, label=controller)
                axes.fill_between(x, mean - ci, mean + ci, color=colour, alpha=0.2)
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


def write_summary(out: str | os.PathLike[str]) -> list[Path]:
    """Writes ``out/summary`` from ``out``'s rows alone (see the module docs); returns
    the files written."""
    out = Path(out)
    meta, rows = load_results(out)
    records = summarize(meta, rows)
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
