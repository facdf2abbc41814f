"""``fsapio score``: the safety assessment applied to recorded flights.

Reads a flight log ([`fsapio.flight_log`][fsapio.flight_log]: the CSV layout of ``fsapio run``, or
the same columns in a Parquet file),
computes the indicators, the safety score and the zone of every drone at every
timestamp with [`fsapio.evaluate`][fsapio.evaluate], on a minimal scenario built from the log: the
log's drones, each drone's last position as its goal, no obstacles and the paper's
parameters — or, with ``--scenario SCENARIO``, that scenario's cylinders (two more
indicator columns) and parameters — with ``safety.perception_radius``,
``safety.theta1`` and ``safety.theta2`` from the options when given.

The frozen frame: ``--model MODEL.json`` (a [`fsapio.SafetyModel`][fsapio.SafetyModel], e.g. the
``safety_model.json`` of ``fsapio run``; the columns of the log's indicator rows,
``safety.columns`` and the cylinders of ``--scenario`` decide them: ``fsapio score
DIR/trajectory.csv --scenario DIR/scenario.toml --model DIR/safety_model.json``
reproduces the scores of the run in ``DIR``);
otherwise the general frame (docs/method.md §2a), the frame runs score in by default,
when the log's parameters are the ones it was fitted with; otherwise, or with
``--fit-on-log``, a frame fitted on the log itself, on the indicator rows of every
drone at every timestamp (variance threshold 0.9). The frame is written to
``safety_model.json`` so that other logs can be scored in the same frame.

Rows are matched into instants within ``--time-tolerance`` seconds (default a
quarter of the log's sampling interval;
[`fsapio.flight_log.match_timestamps`][fsapio.flight_log.match_timestamps]), so a drone whose clock
is off by a millisecond is still scored with the others; rows that match no other drone are counted
in a warning on standard error. A drone absent at some timestamps is scored only where present (the
indicators of a timestamp are computed among the drones present at it). Writes into ``--out``
(default ``out/<log name>-scores``): ``scores.csv`` (``t,id,score,zone`` and the indicators, one row
per drone present per timestamp), ``safety_model.json``, ``manifest.json`` (the log, scenario and
model that made the folder's files), ``metrics.json`` (only when every drone is present at every
timestamp: the metrics of docs/method.md §6 over the log; arrival and formation error then refer to
the last positions) and the timeline figures of
[`fsapio.figures.plots.save_score_figures`][fsapio.figures.save_score_figures].
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from fsapio import _fsapio
from fsapio._atomic import atomic_open
from fsapio._fsapio import ConfigError, InvalidArgumentError
from fsapio._parameters import default_real
from fsapio._result_dir import MANIFEST_NAME, check_out, result_folder
from fsapio._uninterrupted import uninterrupted
from fsapio.cli._common import (
    add_format_argument,
    add_out_arguments,
    plots_module,
    positive_float,
    resolve_scenario,
    slug,
    write_json,
    write_text,
)
from fsapio.cli.run import ZONE_NAMES
from fsapio.flight_log import (
    FlightLog,
    UnmatchedRowsWarning,
    read_flight_log,
    unmatched_message,
)
from fsapio.flight_log.memory import estimated_rows, require_memory
from fsapio.obstacles import Cylinder
from fsapio.runs import SimResult, evaluate, general_frame, recorded
from fsapio.safety import SafetyModel, zones
from fsapio.scenario import PARAMETERS, Scenario


def indicator_columns(with_obstacles: bool, columns: str = "closest-approach") -> list[str]:
    """The indicator row's column names: the eight, then the obstacle columns when the
    scenario has cylinders, then the closest-approach columns of ``columns`` (a
    ``safety.columns`` name; the core's row layout, ``safety/rows.rs``)."""
    return list(_fsapio.indicator_row_names(columns, with_obstacles))


def unit_interval(text: str) -> float:
    """argparse type: a number in [0, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1]; got {text}")
    return value


def seconds_or_zero(text: str) -> float:
    """argparse type: a finite number of seconds >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0; got {text}")
    return value


def byte_count(text: str) -> int:
    """argparse type: a size in bytes, ``123``, ``500M``, ``4G`` (powers of 1000), > 0."""
    units = {"": 1, "K": 10**3, "M": 10**6, "G": 10**9, "T": 10**12}
    number, unit = text.strip().upper().removesuffix("B"), ""
    if number[-1:] in ("K", "M", "G", "T"):
        number, unit = number[:-1], number[-1]
    try:
        value = float(number) * units[unit]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a size such as 500M or 4G; got {text!r}"
        ) from None
    if not (math.isfinite(value) and value >= 1):
        raise argparse.ArgumentTypeError(f"must be at least 1 byte; got {text}")
    return int(value)


def register(subparsers: Any) -> None:
    """Adds ``score``."""
    parser = subparsers.add_parser(
        "score",
        help="score the safety of recorded trajectories (a flight log, CSV or Parquet)",
        description="Compute the indicators, safety scores and zones of every drone at "
        "every timestamp of a flight log (CSV with a header: t,id,x,y,z required; "
        "vx,vy,vz optional, else derived by finite differences).",
        epilog="Files written: scores.csv, safety_model.json, metrics.json (complete logs), "
        "figures scores, zones, separation.",
    )
    parser.add_argument("log", metavar="LOG.csv", type=Path, help="the flight log")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        help="take the cylinders and parameters from this scenario (built-in or file)",
    )
    parser.add_argument(
        "--perception-radius",
        type=positive_float,
        metavar="R",
        help="perception radius R of the indicators, m (default "
        f"{PARAMETERS['safety.perception_radius'].default:g}, or the scenario's)",
    )
    parser.add_argument(
        "--model",
        type=Path,
        metavar="MODEL.json",
        help="score in this frozen frame (default: the general frame, or one fitted on the "
        "log when the parameters are not the general frame's)",
    )
    parser.add_argument(
        "--fit-on-log",
        action="store_true",
        help="fit the frame on the log itself (its scores then rank this log's drone-steps "
        "against one another only)",
    )
    parser.add_argument(
        "--time-tolerance",
        type=seconds_or_zero,
        metavar="S",
        help="rows whose timestamps lie within S seconds are one instant (default: a "
        "quarter of the log's sampling interval; 0: exact times)",
    )
    parser.add_argument(
        "--theta1",
        type=unit_interval,
        help=f"safe zone threshold (default {PARAMETERS['safety.theta1'].default:g}, "
        "or the scenario's)",
    )
    parser.add_argument(
        "--theta2",
        type=unit_interval,
        help=f"high-risk threshold (default {PARAMETERS['safety.theta2'].default:g}, "
        "or the scenario's)",
    )
    parser.add_argument(
        "--max-memory",
        type=byte_count,
        metavar="BYTES",
        help="refuse a log whose scoring needs more than this (e.g. 4G; default: the "
        "memory available to the process)",
    )
    add_out_arguments(parser, "out/<log name>-scores")
    add_format_argument(parser)
    parser.add_argument("--no-figures", action="store_true", help="data files only")
    parser.add_argument("--quiet", action="store_true", help="no summary")
    parser.set_defaults(func=handle)


def load_model(path: Path, n_features: int, with_obstacles: bool) -> SafetyModel:
    """A SafetyModel JSON; any problem is a ConfigError naming the file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(str(path), None, error.strerror or str(error)) from None
    try:
        model = SafetyModel.from_json(text)
    except ValueError as error:
        raise ConfigError(str(path), None, " ".join(str(error).split())) from None
    if model.n_features != n_features:
        hint = (
            "fit the model on a scenario with obstacles, or with the same safety.columns"
            if with_obstacles
            else "give --scenario with the cylinders the model was fitted with, or a model "
            "fitted with the same safety.columns"
        )
        raise ConfigError(
            str(path),
            "n_features",
            f"the model has {model.n_features} features; the indicator rows of this log "
            f"have {n_features} ({hint})",
        )
    return model


def log_scenario(
    log: FlightLog,
    columns: np.ndarray,
    rows: np.ndarray,
    parameters: dict[str, Any],
    obstacles: list[Cylinder],
) -> Scenario:
    """The minimal scenario of drones ``columns`` over timestamps ``rows``."""
    span = float(log.times[rows[-1]] - log.times[rows[0]])
    return Scenario(
        log.positions[rows[0]][columns],
        log.velocities[rows[0]][columns],
        goals=log.positions[rows[-1]][columns],
        obstacles=obstacles,
        parameters={**parameters, "sim.duration": span if span > 0 else 1.0},
        name=Path(log.source).stem,
    )


def segments(present: np.ndarray) -> list[np.ndarray]:
    """Runs of consecutive timestamps with the same drones present (indices)."""
    change = np.flatnonzero((present[1:] != present[:-1]).any(axis=1)) + 1
    bounds = [0, *change.tolist(), len(present)]
    return [np.arange(a, b) for a, b in itertools.pairwise(bounds)]


SCORE_METRICS: tuple[str, ...] = ("safety_score", "zone_safe", "zone_alert", "zone_high_risk")
"""The metrics of docs/method.md §6 that depend on the frame: per step, the mean score
and the share of drones in each zone, averaged over the steps. A frame fitted on the
log is known only after the indicators, so ``score_log`` scores the indicator rows
again in it and recomputes these (in the core's order of summation: the same bits)."""

#: Bytes per logged row ``fsapio score`` may need beyond the interpreter and its
#: modules, for the check before reading: the log read and its grids, the evaluation's
#: copies and recording, the result. Its resident peak is about 400 (1 M rows; tested
#: to stay below this by tests/unit/test_flight_log_memory.py); under an address-space
#: limit (``ulimit -v``) the allocators' reservations count too, and 1 M rows needed
#: about 650 there. Memory the native core is refused aborts the process, so the check
#: errs on the high side.
SCORE_BYTES_PER_ROW = 800

#: Rows of scores.csv converted and written per block.
WRITE_BLOCK_ROWS = 1 << 16


def _sequential_mean(values: np.ndarray) -> float:
    """The metric accumulator's mean over steps of per-step means over drones: sums
    left to right (``np.cumsum``), as the core's ``iter().sum()`` adds."""
    per_drone = 1.0 / max(values.shape[1], 1)
    per_step = np.cumsum(values, axis=1)[:, -1] * per_drone if values.shape[1] else values[:, 0]
    return float(np.cumsum(per_step)[-1] / max(len(per_step), 1))


def rescored(result: SimResult, model: SafetyModel, theta1: float, theta2: float) -> SimResult:
    """``result`` with its indicator rows scored in ``model`` (the scores and zones
    [`fsapio.evaluate`][fsapio.evaluate] would give in it) and the ``SCORE_METRICS`` of a
    result with metrics recomputed to match."""
    indicators = recorded(result, "indicators")
    t, n, m = indicators.shape
    scores = model.score(indicators.reshape(t * n, m)).reshape(t, n)
    zone_codes = zones(scores.reshape(-1), theta1, theta2).reshape(t, n)
    metrics = dict(result.metrics)
    if metrics:
        metrics["safety_score"] = _sequential_mean(scores)
        for code, name in enumerate(SCORE_METRICS[1:]):
            metrics[name] = _sequential_mean((zone_codes == code).astype(float))
    arrays = {
        "times": result.times,
        "positions": recorded(result, "positions"),
        "velocities": recorded(result, "velocities"),
        "scores": scores,
        "zones": zone_codes,
        "indicators": indicators,
    }
    return SimResult(arrays, metrics, model, result.scenario, result.controller, 0, 1)


def _segment(array: np.ndarray, rows: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """``array[rows][:, columns]`` for consecutive ``rows``: a view when every drone is
    present, one copy otherwise."""
    block = array[rows[0] : rows[-1] + 1]
    return block if len(columns) == array.shape[1] else block[:, columns]


def score_log(
    log: FlightLog,
    parameters: dict[str, Any],
    model: SafetyModel | None,
    obstacles: list[Cylinder] | None = None,
    *,
    fit_on_log: bool = False,
) -> tuple[SimResult, SafetyModel]:
    """Scores every drone present at every timestamp among ``obstacles`` (default
    none); absent entries are NaN (score, indicators, positions) and -1 (zone). Returns
    the result and the frame used: ``model``; or (None) the general frame
    ([`fsapio.general_frame`][fsapio.general_frame] of the log's scenario) when it fits the
    parameters; or, when it does not or with ``fit_on_log``, a frame fitted on the log's own
    indicator rows (variance threshold ``safety.variance_threshold``, default 0.9). The indicators
    are computed once (one [`fsapio.evaluate`][fsapio.evaluate] per run of timestamps with the same
    drones present); a fitted frame then scores them."""
    obstacles = list(obstacles or [])
    t, n = log.present.shape
    m = len(
        indicator_columns(bool(obstacles), parameters.get("safety.columns", "closest-approach"))
    )
    parts = []
    if model is None and not fit_on_log:
        first = segments(log.present)[0]
        model = general_frame(
            log_scenario(log, np.flatnonzero(log.present[first[0]]), first, parameters, obstacles)
        )
    placeholder = model or SafetyModel.fit(np.vstack([np.zeros(m), np.eye(m)]))
    for rows in segments(log.present):
        columns = np.flatnonzero(log.present[rows[0]])
        scenario = log_scenario(log, columns, rows, parameters, obstacles)
        positions = _segment(log.positions, rows, columns)
        velocities = _segment(log.velocities, rows, columns)
        result = evaluate(
            scenario, log.times[rows[0] : rows[-1] + 1], positions, velocities, placeholder
        )
        # the recording's copies of the positions and velocities are the inputs' values:
        # keep the inputs (views of the log when every drone is present), free the copies
        result.positions, result.velocities = positions, velocities
        del positions, velocities
        parts.append((rows, columns, result))
    if model is None:
        pooled = [recorded(p[-1], "indicators").reshape(-1, m) for p in parts]
        model = SafetyModel.fit(
            pooled[0] if len(pooled) == 1 else np.concatenate(pooled),
            parameters.get("safety.variance_threshold", default_real("safety.variance_threshold")),
        )
        del pooled
        theta = (
            parameters.get("safety.theta1", default_real("safety.theta1")),
            parameters.get("safety.theta2", default_real("safety.theta2")),
        )
        parts = [(rows, columns, rescored(r, model, *theta)) for rows, columns, r in parts]
    if len(parts) == 1 and log.complete:
        return parts[0][-1], model
    arrays = {
        "times": log.times,
        "positions": log.positions,
        "velocities": log.velocities,
        "scores": np.full((t, n), np.nan),
        "zones": np.full((t, n), -1, dtype=np.int8),
        "indicators": np.full((t, n, m), np.nan),
    }
    for rows, columns, result in parts:
        grid = np.ix_(rows, columns)
        arrays["scores"][grid] = result.scores
        arrays["zones"][grid] = result.zones
        arrays["indicators"][grid] = result.indicators
    first_seen = log.present.argmax(axis=0)
    last_seen = t - 1 - log.present[::-1].argmax(axis=0)
    everyone = Scenario(
        log.positions[first_seen, np.arange(n)],
        log.velocities[first_seen, np.arange(n)],
        goals=log.positions[last_seen, np.arange(n)],
        obstacles=obstacles,
        parameters=parameters,
        name=Path(log.source).stem,
    )
    return SimResult(arrays, {}, model, everyone, "external", 0, 1), model


def _needs_quoting(text: str) -> bool:
    return any(c in text for c in ',"\r\n')


def write_scores_csv(log: FlightLog, result: SimResult, path: Path) -> Path:
    """``t,id,score,zone`` + the indicator columns (the scenario's), one row per drone
    present per timestamp, in time order then the log's drone order; floats in their
    shortest round-trip form (Arrow's CSV writer), written block by block
    (``WRITE_BLOCK_ROWS``) so the text is never held whole."""
    with uninterrupted():  # see fsapio._uninterrupted
        import pyarrow as pa
        import pyarrow.csv as pacsv

    indicators = recorded(result, "indicators")
    scores, zone_codes = recorded(result, "scores"), recorded(result, "zones")
    names = list(result.scenario.indicator_names)
    header = ["t", "id", "score", "zone", *names]
    ids = pa.array(list(log.ids), type=pa.string())
    zone_names = pa.array(list(ZONE_NAMES), type=pa.string())
    # Arrow quotes every text cell unless told not to; ids that need quotes get them.
    quoting = "needed" if any(_needs_quoting(i) for i in log.ids) else "none"
    options = pacsv.WriteOptions(include_header=False, quoting_style=quoting)
    schema = pa.schema(
        [
            ("t", pa.float64()),
            ("id", pa.dictionary(pa.int32(), pa.string())),
            ("score", pa.float64()),
            ("zone", pa.dictionary(pa.int8(), pa.string())),
            *((name, pa.float64()) for name in names),
        ]
    )
    timestamps = len(log.times)
    per_block = max(WRITE_BLOCK_ROWS // max(len(log.ids), 1), 1)
    with atomic_open(path, "wb") as handle:
        handle.write((",".join(header) + "\n").encode())
        with pacsv.CSVWriter(handle, schema, write_options=options) as writer:
            for start in range(0, timestamps, per_block):
                block = slice(start, min(start + per_block, timestamps))
                at, drone = np.nonzero(log.present[block])
                at += start
                columns = [
                    pa.array(log.times[at]),
                    pa.DictionaryArray.from_arrays(pa.array(drone.astype(np.int32)), ids),
                    pa.array(scores[at, drone]),
                    pa.DictionaryArray.from_arrays(pa.array(zone_codes[at, drone]), zone_names),
                    *(pa.array(indicators[at, drone, k]) for k in range(len(names))),
                ]
                writer.write_batch(pa.record_batch(columns, schema=schema))
    return path


def frame_description(model: SafetyModel, model_path: Path | None, rows: int) -> dict[str, Any]:
    """What the scores were computed in, for the summary, ``metrics.json`` and the
    manifest: ``source`` (``"model"``: a given frame; ``"general"``: the general
    frame; ``"this log"``: fitted on the scored log), ``name``
    ([`SafetyModel.name`][fsapio.SafetyModel.name]), ``file``, ``calibration``, ``components``,
    ``features``, ``variance_threshold`` and ``fitted_rows`` (the indicator rows
    fitted, for a frame fitted on the log)."""
    if model_path is not None:
        source = "model"
    elif model.name == "fitted":
        source = "this log"
    else:
        source = "general"
    return {
        "source": source,
        "name": model.name,
        "file": None if model_path is None else str(model_path),
        "calibration": model.calibration,
        "components": model.n_components,
        "features": model.n_features,
        "variance_threshold": model.variance_threshold,
        "fitted_rows": rows if source == "this log" else None,
    }


def frame_sentence(frame: dict[str, Any]) -> str:
    """The summary's line on the frame (see ``frame_description``)."""
    shape = (
        f"calibration {frame['calibration']}, {frame['components']} of {frame['features']} "
        "components"
    )
    if frame["source"] == "model":
        return f"frame: --model {frame['file']} ({shape})"
    if frame["source"] == "general":
        return (
            f"frame: the general frame {frame['name']} ({shape}; docs/method.md §2a), the "
            "frame runs score in by default: comparable with another log's and a run's"
        )
    return (
        f"frame: fitted on this log itself ({frame['fitted_rows']} indicator rows, variance "
        f"threshold {frame['variance_threshold']:g}, {shape}): the scores rank this log's "
        "drone-steps against one another and are not comparable with another log's or a "
        "run's; give --model to score in a fixed frame"
    )


def check_log_memory(path: Path, budget: int | None) -> None:
    """Refuses, before reading, a log whose scoring would need more memory than
    ``budget`` bytes (None: what the process can still allocate): about
    ``SCORE_BYTES_PER_ROW`` per row of ``estimated_rows``."""
    try:
        rows = estimated_rows(path)
    except OSError:
        return  # the reader names the problem
    with uninterrupted():  # the reader's modules, loaded first: their address space counts
        import pyarrow.compute
        import pyarrow.csv
        import pyarrow.parquet  # noqa: F401
    require_memory(
        str(path),
        rows * SCORE_BYTES_PER_ROW,
        f"about {rows} rows (scoring holds the whole log: about {SCORE_BYTES_PER_ROW} B a row)",
        budget,
        "--max-memory" if budget is not None else "the memory this process can still allocate",
    )


def _out_of_memory(path: Path) -> ConfigError:
    return ConfigError(
        str(path),
        None,
        "ran out of memory while scoring "
        f"(about {SCORE_BYTES_PER_ROW} B a row of the log are needed); split the log by time",
    )


def handle(args: argparse.Namespace) -> int:
    """Runs ``fsapio score``."""
    parameters: dict[str, Any] = {}
    obstacles: list[Cylinder] = []
    if args.scenario is not None:
        scenario, _ = resolve_scenario(args.scenario, 0)
        parameters = scenario.parameters()
        del parameters["guidance.cruise_speed"]  # per group; the log's goals have their own
        obstacles = scenario.obstacles
    for option, name in (
        ("perception_radius", "safety.perception_radius"),
        ("theta1", "safety.theta1"),
        ("theta2", "safety.theta2"),
    ):
        if getattr(args, option) is not None:
            parameters[name] = getattr(args, option)
    theta1 = parameters.get("safety.theta1", default_real("safety.theta1"))
    theta2 = parameters.get("safety.theta2", default_real("safety.theta2"))
    if theta1 >= theta2:
        raise InvalidArgumentError(f"theta1 ({theta1}) must be below theta2 ({theta2})")
    out = args.out or Path("out") / f"{slug(args.log.stem)}-scores"
    check_out(out, args.overwrite)
    check_log_memory(args.log, args.max_memory)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnmatchedRowsWarning)  # printed below, once
            log = read_flight_log(args.log, args.time_tolerance)
    except MemoryError:
        raise _out_of_memory(args.log) from None
    if log.skipped_rows:
        print(
            f"fsapio: warning: {args.log}: skipped {log.skipped_rows} rows with an empty, "
            "NaN or infinite number",
            file=sys.stderr,
        )
    if log.unmatched_rows:
        print(f"fsapio: warning: {unmatched_message(log)}", file=sys.stderr)
    n_features = len(
        indicator_columns(bool(obstacles), parameters.get("safety.columns", "closest-approach"))
    )
    model = load_model(args.model, n_features, bool(obstacles)) if args.model is not None else None
    try:
        result, model = score_log(log, parameters, model, obstacles, fit_on_log=args.fit_on_log)
    except MemoryError:
        raise _out_of_memory(args.log) from None
    frame = frame_description(model, args.model, int(log.present.sum()))
    identity = {
        "log": str(args.log),
        "scenario": args.scenario,
        "model": None if args.model is None else str(args.model),
        "frame": frame,
        "time_tolerance": log.time_tolerance,  # s, the one used (given or derived)
    }
    with result_folder(out, identity, args.overwrite) as folder:
        written = [
            write_scores_csv(log, result, folder / "scores.csv"),
            write_text(folder / "safety_model.json", model.to_json() + "\n"),
        ]
        if log.complete:
            written.append(
                write_json(
                    folder / "metrics.json",
                    {"log": str(args.log), "frame": frame, "metrics": result.metrics},
                )
            )
        if not args.no_figures:
            written += plots_module().save_score_figures(result, folder, fmt=args.format)
    written.append(Path(MANIFEST_NAME))
    if not args.quiet:
        scored = int(log.present.sum())
        zones = recorded(result, "zones")[log.present]
        shares = ", ".join(
            f"{name} {np.mean(zones == code):.1%}" for code, name in enumerate(ZONE_NAMES)
        )
        print(
            f"{args.log}: {len(log.ids)} drones, {len(log.times)} timestamps, "
            f"{scored} drone-steps scored"
            + (" (velocities derived from positions)" if log.derived_velocities else "")
        )
        if log.duplicate_rows:
            print(f"  {log.duplicate_rows} duplicate rows dropped")
        if log.aligned_rows:
            print(
                f"  {log.aligned_rows} rows matched to another drone's timestamp "
                f"(within {log.time_tolerance:g} s)"
            )
        if not log.complete:
            print(f"  {log.present.size - scored} drone-steps absent (not scored)")
        print(f"  zones: {shares}")
        print(f"  {frame_sentence(frame)}")
        print(f"wrote {len(written)} files to {out}/: {', '.join(p.name for p in written)}")
    return 0
