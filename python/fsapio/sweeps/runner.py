"""Parameter sweeps and Monte-Carlo studies: [`sweep`][fsapio.sweep].

A sweep (``fsapio.sweeps.spec``) expands into runs — one per (grid point,
controller, seed) — and each run becomes one row: its values, seed, controller, the
kept metrics, its wall time and the worker that ran it. Runs execute

- on this machine by default: a thread pool with one thread per core (``workers``);
  [`fsapio.simulate`][fsapio.simulate] releases the GIL, so threads run in parallel with no
  cluster to start;
- on a Dask cluster when given a scheduler address (``"tcp://host:8786"``) or a
  ``distributed.Client``: one task per run, retried elsewhere when its worker
  dies, consumed with ``as_completed``. Any cluster dask.distributed reaches works
  (``dask scheduler`` / ``dask worker``, dask-jobqueue on Slurm or PBS, Kubernetes).

Rows stream to ``out`` as they finish (``fsapio.sweeps.store``); running the same
sweep again with the same ``out`` skips the runs already written. A run whose
simulation raises is a *failure*: reported, listed in ``failures.json``, not written,
and so tried again by the next session.

(The package is ``fsapio.sweeps``, not ``fsapio.sweep``, so that it never shadows the function
``fsapio.sweep``.)
"""

from __future__ import annotations

import collections
import itertools
import json
import os
import socket
import threading
import time
import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fsapio import _fsapio, runs
from fsapio._fsapio import InvalidArgumentError, __version__
from fsapio.safety import SafetyModel
from fsapio.sweeps.options import build_scenario
from fsapio.sweeps.spec import SweepSpec, load_sweep
from fsapio.sweeps.store import ResultStore, SweepError, load_results, write_failures, write_rows
from fsapio.sweeps.summary import write_summary

__all__ = ["SweepError", "SweepResult", "load_results", "sweep"]

_NOT_RECORDED = 10**9  # record_every beyond any run: keep the metrics, not the arrays


# --------------------------------------------------------------------- one run
_frames: collections.OrderedDict[str, SafetyModel] = collections.OrderedDict()
_frame_locks: dict[str, threading.Lock] = {}
_frames_lock = threading.Lock()


def _point_frame(
    ref: tuple[str, Any], identity: str, values: Mapping[str, Any], seed: int
) -> SafetyModel:
    """The frozen frame of a grid point: [`fsapio.default_frame`][fsapio.default_frame] of its
    nominal geometry (as [`fsapio.compare`][fsapio.compare] picks it), cached per process (256
    points)."""
    key = json.dumps([identity, values, seed], sort_keys=True)
    with _frames_lock:
        if key in _frames:
            _frames.move_to_end(key)
            return _frames[key]
        lock = _frame_locks.setdefault(key, threading.Lock())
    with lock:
        with _frames_lock:
            if key in _frames:
                return _frames[key]
        model = runs.default_frame(build_scenario(ref, values, seed, nominal=True))
        with _frames_lock:
            _frames[key] = model
            _frame_locks.pop(key, None)
            while len(_frames) > 256:
                _frames.popitem(last=False)
    return model


def execute_run(ref: tuple[str, Any], task: Mapping[str, Any]) -> dict[str, Any]:
    """Flies one run (``task``: a row's identity, the values, the kept metrics, the
    frame mode) and returns its row; a run that raises returns ``{"error": ...}``
    instead. This is the function a Dask worker executes."""
    identity = {k: task[k] for k in ("run_id", "point", "controller", "seed")}
    try:
        scenario = build_scenario(ref, task["values"], task["seed"])
        model = (
            _point_frame(ref, task["scenario"], task["values"], task["nominal_seed"])
            if task["frame"] == "point"
            else None
        )
        start = time.perf_counter()
        result = runs.simulate(scenario, task["controller"], task["seed"], _NOT_RECORDED, model)
        wall_time = time.perf_counter() - start
        metrics = {name: float(result.metrics[name]) for name in task["metrics"]}
    except Exception as err:
        return {**identity, "error": f"{type(err).__name__}: {err}"}
    return {
        **identity,
        **task["values"],
        **metrics,
        "wall_time": wall_time,
        "worker": f"{socket.gethostname()}:{os.getpid()}",
    }


# ------------------------------------------------------------------- executors
def _run_local(
    ref: tuple[str, Any], tasks: list[dict[str, Any]], workers: int, collect: Callable
) -> None:
    from concurrent.futures import ThreadPoolExecutor, as_completed

    # Ctrl-C reaches the main thread only. The pool's threads run inside ``scope``;
    # cancelling it stops their native calls at the next step (KeyboardInterrupt, which
    # execute_run does not turn into an error row) *and* any call a thread starts later
    # — one still building its scenario, or waiting for the point's frame, when the
    # signal came — so that shutdown() below waits milliseconds, not whole runs.
    scope = _fsapio.CancelScope()
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="fsapio-sweep")
    try:
        futures = [pool.submit(_in_scope, scope, ref, task) for task in tasks]
        for future in as_completed(futures):
            collect(future.result())
    finally:
        # Leaving early (Ctrl-C, SIGTERM, a failed write): stop the running runs. After
        # a complete sweep nothing runs and this changes nothing.
        scope.cancel()
        # Drop what has not started; wait for the (now stopping) running ones.
        pool.shutdown(wait=True, cancel_futures=True)


def _in_scope(
    scope: _fsapio.CancelScope, ref: tuple[str, Any], task: Mapping[str, Any]
) -> dict[str, Any]:
    with scope:
        return execute_run(ref, task)


def _connect(address: str, timeout: float) -> Any:
    try:
        from distributed import Client
    except ImportError:
        raise SweepError(
            "a Dask scheduler needs dask.distributed: pip install 'fsapio[dask]'"
        ) from None
    try:
        return Client(address, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise SweepError(
            f"cannot reach the Dask scheduler at {address} within {timeout:g} s ({err})"
        ) from None


def _run_dask(
    client: Any,
    ref: tuple[str, Any],
    tasks: list[dict[str, Any]],
    retries: int,
    collect: Callable,
    window: int = 4096,
) -> None:
    """Submits the runs to ``client``'s cluster, at most ``window`` in flight (the
    scheduler holds a bounded graph however large the sweep), and collects each row
    as it finishes."""
    from distributed import as_completed

    session = uuid.uuid4().hex[:8]
    shipped = client.scatter(ref, broadcast=False) if ref[0] == "data" else ref
    queue = iter(tasks)
    in_flight: dict[Any, dict[str, Any]] = {}
    attempts: dict[str, int] = {}

    def submit(task: dict[str, Any]) -> Any:
        # Explicit, readable keys unique to this session and attempt (pure=False
        # semantics: two sessions never share a result); retries= covers a task that
        # erred on a worker, the scheduler reruns a task whose worker died.
        attempt = attempts.get(task["run_id"], 0)
        future = client.submit(
            execute_run,
            shipped,
            task,
            key=f"fsapio-run-{task['run_id']}-{session}-{attempt}",
            pure=False,
            retries=retries,
        )
        in_flight[future] = task
        return future

    finished = as_completed([submit(t) for t in itertools.islice(queue, window)], loop=client.loop)
    try:
        for future in finished:
            task = in_flight.pop(future)
            try:
                row = future.result()
            except Exception as err:
                # The simulation's own errors come back as rows; this is the cluster
                # failing the task (KilledWorker after repeated deaths, a result lost
                # with its worker, a cancelled future): submit it again, twice at most.
                attempts[task["run_id"]] = attempts.get(task["run_id"], 0) + 1
                if attempts[task["run_id"]] <= retries:
                    future.release()
                    finished.add(submit(task))
                    continue
                row = {
                    **{k: task[k] for k in ("run_id", "point", "controller", "seed")},
                    "error": f"{type(err).__name__}: {err}",
                }
            future.release()
            collect(row)
            following = next(queue, None)
            if following is not None:
                finished.add(submit(following))
    except BaseException:
        client.cancel(list(in_flight))
        raise


# ------------------------------------------------------------------ collecting
class _Collector:
    """Buffers finished rows and writes one part per ``batch_size`` rows or
    ``flush_seconds`` s, whichever comes first; counts failures for the bar."""

    def __init__(self, store: ResultStore, bar: Any, batch_size: int, flush_seconds: float):
        self.store = store
        self.bar = bar
        self.batch_size = batch_size
        self.flush_seconds = flush_seconds
        self.buffer: list[dict[str, Any]] = []
        self.failures: list[dict[str, Any]] = []
        self.written = 0
        self.last_flush = time.monotonic()

    def __call__(self, row: dict[str, Any]) -> None:
        if "error" in row:
            self.failures.append(row)
            self.bar.set_postfix(failed=len(self.failures), refresh=False)
        else:
            self.buffer.append(row)
        self.bar.update(1)
        if (
            len(self.buffer) >= self.batch_size
            or time.monotonic() - self.last_flush >= self.flush_seconds
        ):
            self.flush()

    def flush(self) -> None:
        rows, self.buffer = self.buffer, []
        if rows:
            try:
                self.store.write_part(rows)
            except BaseException:  # e.g. Ctrl-C mid-write: keep them for the next flush
                self.buffer = rows + self.buffer
                raise
            self.written += len(rows)
        self.last_flush = time.monotonic()


# ----------------------------------------------------------------------- result
@dataclass
class SweepResult:
    """What a sweep did.

    Parameters
    ----------
    out
        The result folder.
    rows
        Every row in ``out``, in run order.
    total
        The sweep's runs.
    skipped
        Runs already written by an earlier session.
    ran
        Runs written now.
    failures
        Rows ``{run_id, point, controller, seed, error}``.
    wall_time
        s.
    summary
        The summary files written (empty when ``summary=False``).
    """

    out: Path
    rows: list[dict[str, Any]]
    total: int
    skipped: int
    ran: int
    failures: list[dict[str, Any]]
    wall_time: float
    summary: list[Path]

    @property
    def complete(self) -> bool:
        """Whether every run of the sweep has its row."""
        return len(self.rows) == self.total


def _as_spec(
    spec: SweepSpec | str | os.PathLike[str] | Mapping[str, Any], quiet: bool = True
) -> SweepSpec:
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load_sweep(spec, quiet=quiet)
    if isinstance(spec, Mapping):
        return SweepSpec.from_dict(spec, quiet=quiet)
    raise TypeError(f"spec must be a path, a mapping or a SweepSpec; got {type(spec).__name__}")


def default_out(spec: SweepSpec) -> Path:
    """``<sweep file stem>-results`` in the current directory (``sweep-results`` for a
    spec not read from a file)."""
    stem = Path(spec.file).stem if spec.file != "<sweep>" else "sweep"
    return Path(f"{stem}-results")


def sweep(
    spec: SweepSpec | str | os.PathLike[str] | Mapping[str, Any],
    client: Any = None,
    out: str | os.PathLike[str] | None = None,
    *,
    workers: int | None = None,
    format: str = "parquet",
    quiet: bool = True,
    summary: bool = True,
    batch_size: int = 64,
    flush_seconds: float = 10.0,
    retries: int = 2,
    connect_timeout: float = 5.0,
    interval: str = "bca",
    baseline: str | None = None,
) -> SweepResult:
    """Runs a sweep and streams its rows to ``out`` (see the module docs).

    Rerunning with the same ``out`` resumes.

    Parameters
    ----------
    spec
        A sweep file's path, its content as a mapping, or a [`SweepSpec`][fsapio.SweepSpec].
    client
        ``None`` (this machine, ``workers`` threads), a scheduler address, a
        ``distributed.Client`` (not closed here) or a cluster object (``LocalCluster``,
        dask-jobqueue's ``SLURMCluster``, …).
    out
        The result folder (None: ``<sweep file stem>-results`` in the current directory,
        ``sweep-results`` for a spec not read from a file).
    workers
        Threads on this machine (default one per core); only without ``client``.
    format
        ``"parquet"`` or ``"csv"`` for new parts.
    quiet
        ``False`` shows progress.
    summary
        Write ``out/summary`` at the end
        ([`fsapio.sweeps.summary.write_summary`][fsapio.sweeps.summary.write_summary]).
    batch_size
        Finished rows are written as one part per ``batch_size`` rows (≥ 1) or
    flush_seconds
        per ``flush_seconds`` s (≥ 0), whichever comes first.
    retries
        On a Dask cluster: how often a task that erred on a worker, or that the cluster
        failed (a lost worker, a lost result), is submitted again.
    connect_timeout
        How long to wait for the scheduler, s.
    interval
        The summary's interval method (``"bca"``, ``"percentile"`` or ``"t"``).
    baseline
        A controller the summary pairs the others against, or None.

    Returns
    -------
    SweepResult
        The rows, counts, failures and summary files.

    Raises
    ------
    ValueError
        ``workers`` not a positive int or given with ``client``, ``batch_size < 1`` or
        ``flush_seconds < 0``.
    SweepError
        An ``out`` holding another sweep, or an unreachable scheduler (after
        ``connect_timeout`` s, before anything is written).
    ConfigError
        A problem in the sweep file.
    """
    from fsapio._progress import progress  # tqdm: imported when a sweep runs

    started = time.perf_counter()
    spec = _as_spec(spec, quiet)
    out = Path(out) if out is not None else default_out(spec)
    if workers is not None and (
        isinstance(workers, bool) or int(workers) != workers or workers < 1
    ):
        raise InvalidArgumentError(f"workers must be a positive int; got {workers!r}")
    if workers is not None and client is not None:
        raise InvalidArgumentError(
            "workers is for local sweeps; a Dask cluster's size is set where it runs"
        )
    if batch_size < 1 or flush_seconds < 0:
        raise InvalidArgumentError("batch_size must be >= 1 and flush_seconds >= 0")
    owned = None
    if not isinstance(client, str) and hasattr(client, "scheduler_address"):
        client = client.scheduler_address  # a cluster object (LocalCluster, SLURMCluster)
    if isinstance(client, str):
        client = owned = _connect(client, connect_timeout)
    try:
        meta = {
            "format": "fsapio.sweep-results/1",
            "digest": spec.digest(),
            "source": spec.file,
            "spec": spec.to_dict(),
            "columns": [list(c) for c in spec.columns()],
            "total": len(spec),
            "fsapio_version": __version__,
        }
        source = Path(spec.file) if Path(spec.file).is_file() else None
        store = ResultStore.open(out, meta, format, source)
        try:
            # about 45 µs a run: a progress bar for large sweeps (1e6 runs: 45 s)
            expanding = quiet or len(spec) < 10_000
            with progress(len(spec.points), "expanding the sweep", expanding) as bar:
                runs = spec.runs(bar)
            done = store.done_ids()
            todo = [run for run in runs if run.run_id not in done]
            ref = spec.scenario_ref()
            identity = spec.scenario_identity()
            tasks = [
                {
                    "run_id": run.run_id,
                    "point": run.point,
                    "controller": run.controller,
                    "seed": run.seed,
                    "values": run.values,
                    "metrics": list(spec.metrics),
                    "frame": spec.frame,
                    "nominal_seed": spec.seeds[0],
                    "scenario": identity,
                }
                for run in todo
            ]
            where = "local" if client is None else "dask"
            with progress(len(runs), f"sweep ({where})", quiet) as bar:
                bar.update(len(runs) - len(todo))
                collect = _Collector(store, bar, batch_size, flush_seconds)
                try:
                    if client is None:
                        _run_local(ref, tasks, int(workers or os.cpu_count() or 1), collect)
                    else:
                        _run_dask(client, ref, tasks, retries, collect)
                finally:
                    collect.flush()
            write_failures(out, collect.failures)
            _, rows = load_results(out)
            write_rows(out / f"results.{format}", rows, spec.columns(), format)
        finally:
            store.close()
    finally:
        if owned is not None:
            owned.close()
    written = []
    if summary:
        written = write_summary(out, interval, baseline)
    return SweepResult(
        out=out,
        rows=rows,
        total=len(runs),
        skipped=len(runs) - len(todo),
        ran=collect.written,
        failures=collect.failures,
        wall_time=time.perf_counter() - started,
        summary=written,
    )
