//! The runtime of a native call: the GIL released while the core works, Ctrl-C and
//! `fsapio.CancelScope` honoured during long work, progress reported back, and a panic
//! caught before it crosses the boundary (turned into `InternalError` by
//! [`crate::errors`]).

use crate::errors::{internal_error, to_py};
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::Cancel;
use fsapio_core::FsapioError as CoreError;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::cell::RefCell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CancelScope>()
}

/// Runs `work` with the GIL released, turning core errors into `ValueError` and a
/// panic into [`InternalError`](crate::errors::InternalError) that names `call` (a short description of the input).
pub(crate) fn run_released<T, F>(py: Python<'_>, call: impl FnOnce() -> String, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> Result<T, CoreError> + Send,
{
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(result) => result.map_err(to_py),
        Err(panic) => Err(internal_error(panic.as_ref(), call)),
    }
}

/// How often [`run_interruptible`] looks for pending signals while the work runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The message of the `KeyboardInterrupt` a cancelled [`CancelScope`] raises.
const SCOPE_CANCELLED: &str = "cancelled: the fsapio.CancelScope this call runs in was cancelled";

/// [`run_released`] for long work that Ctrl-C must stop: `work` runs on a worker
/// thread with the GIL released, and the calling thread waits for it, looking for
/// pending signals every [`SIGNAL_POLL`] (50 ms) with the GIL re-acquired briefly
/// (`Python::check_signals`, which runs the Python handlers — only on the main
/// thread, as CPython allows). When a handler raises (SIGINT's `KeyboardInterrupt`, or
/// what the CLI installs for SIGTERM), the [`Cancel`] of `work`'s [`RunOptions`] says
/// stop, the worker ends at its next step, and that exception is raised: within 50 ms
/// plus one step. A call on another thread cannot see signals; it stops the same way
/// when a [`CancelScope`] it runs in is cancelled — also when the scope was cancelled
/// before the call began (the sweep's thread pool relies on that). Uninterrupted, the
/// result is exactly that of `work(RunOptions::default())` (the options' `record` is the
/// default; `work` sets its own).
pub(crate) fn run_interruptible<T, F>(py: Python<'_>, call: impl FnOnce() -> String, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(RunOptions<'_>) -> Result<T, CoreError> + Send,
{
    run_interruptible_reporting(py, call, None, work)
}

/// A Python callable `report(done, total)` for [`run_interruptible_reporting`]: `done`
/// counts the steps the work reports to its options' progress (the core's long loops
/// report every step they begin), capped at `total`.
pub(crate) struct Progress {
    pub(crate) report: Py<PyAny>,
    pub(crate) total: u64,
}

impl Progress {
    /// Calls `report` when `done` moved since the last call; its exception stops the work.
    fn report(&self, py: Python<'_>, polls: &AtomicU64, last: &mut Option<u64>) -> PyResult<()> {
        let done = polls.load(Ordering::Relaxed).min(self.total);
        if *last != Some(done) {
            self.report.call1(py, (done, self.total))?;
            *last = Some(done);
        }
        Ok(())
    }
}

/// [`run_interruptible`] that also tells `progress` how far the work has come: from the
/// waiting thread at each signal poll (every 50 ms, never from the work's threads),
/// and once more when the work has finished. An exception raised by the report stops
/// the work like Ctrl-C and is raised in its place.
pub(crate) fn run_interruptible_reporting<T, F>(
    py: Python<'_>,
    call: impl FnOnce() -> String,
    progress: Option<&Progress>,
    work: F,
) -> PyResult<T>
where
    T: Send,
    F: FnOnce(RunOptions<'_>) -> Result<T, CoreError> + Send,
{
    let scopes = EnteredScopes::of_this_thread();
    if scopes.cancelled() {
        return Err(PyKeyboardInterrupt::new_err(SCOPE_CANCELLED));
    }
    let stop = AtomicBool::new(false);
    let polls = AtomicU64::new(0);
    let requested = || stop.load(Ordering::Relaxed) || scopes.cancelled();
    let count = || {
        polls.fetch_add(1, Ordering::Relaxed);
    };
    let counted: Option<&(dyn Fn() + Sync)> = if progress.is_some() { Some(&count) } else { None };
    let mut last = None;
    let (outcome, interrupt) = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let requested = &requested;
            let worker = std::thread::Builder::new()
                .name("fsapio-work".into())
                .stack_size(WORKER_STACK)
                .spawn_scoped(scope, move || {
                    let options = RunOptions { progress: counted, ..RunOptions::default() }
                        .cancelled_by(Cancel::new(requested));
                    let outcome = catch_unwind(AssertUnwindSafe(|| work(options)));
                    let _ = done.send(());
                    outcome
                });
            let worker = match worker {
                Ok(worker) => worker,
                Err(e) => {
                    return (
                        Ok(Err(CoreError::Invalid {
                            name: "threads",
                            problem: format!("cannot start a worker thread: {e}"),
                        })),
                        None,
                    )
                }
            };
            let mut interrupt = None;
            while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(SIGNAL_POLL) {
                if interrupt.is_some() {
                    continue;
                }
                if scopes.cancelled() {
                    interrupt = Some(PyKeyboardInterrupt::new_err(SCOPE_CANCELLED));
                } else if let Err(raised) = Python::attach(|py| {
                    py.check_signals()?;
                    progress.map_or(Ok(()), |p| p.report(py, &polls, &mut last))
                }) {
                    interrupt = Some(raised);
                }
                if interrupt.is_some() {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            let outcome = worker.join().unwrap_or_else(Err);
            (outcome, interrupt)
        })
    });
    if let Some(raised) = interrupt {
        return Err(raised);
    }
    match outcome {
        // The work saw a scope's cancellation before the poll above did.
        Ok(Err(CoreError::Interrupted)) if scopes.cancelled() => {
            Err(PyKeyboardInterrupt::new_err(SCOPE_CANCELLED))
        }
        Ok(Ok(value)) => {
            if let Some(progress) = progress {
                progress.report(py, &polls, &mut last)?;
            }
            Ok(value)
        }
        Ok(Err(error)) => Err(to_py(error)),
        Err(panic) => Err(internal_error(panic.as_ref(), call)),
    }
}

/// [`run_interruptible`] without the worker thread, for short calls made often
/// (`Simulation.step(1)` in a control loop: a thread costs ~150 µs, five steps of 10
/// drones). `work` runs on the calling thread, and its options' [`Cancel`] test itself looks for
/// signals (GIL re-acquired briefly) once [`SIGNAL_POLL`] has passed since the start or
/// the last look — so only `work` that polls on the calling thread, not from rayon
/// workers, can be interrupted this way.
pub(crate) fn run_interruptible_here<T, F>(
    py: Python<'_>,
    call: impl FnOnce() -> String,
    work: F,
) -> PyResult<T>
where
    T: Send,
    F: FnOnce(RunOptions<'_>) -> Result<T, CoreError> + Send,
{
    let scopes = EnteredScopes::of_this_thread();
    if scopes.cancelled() {
        return Err(PyKeyboardInterrupt::new_err(SCOPE_CANCELLED));
    }
    let start = Instant::now();
    let poll = SIGNAL_POLL.as_nanos() as u64;
    let next_look = AtomicU64::new(poll);
    let interrupt = Mutex::new(None);
    let requested = || {
        if scopes.cancelled() {
            return true;
        }
        let now = start.elapsed().as_nanos() as u64;
        if now < next_look.load(Ordering::Relaxed) {
            return false;
        }
        next_look.store(now + poll, Ordering::Relaxed);
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(raised) => {
                *interrupt.lock().unwrap_or_else(|e| e.into_inner()) = Some(raised);
                true
            }
        }
    };
    let options = RunOptions::default().cancelled_by(Cancel::new(&requested));
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(|| work(options))));
    if let Some(raised) = interrupt.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(raised);
    }
    match outcome {
        Ok(Err(CoreError::Interrupted)) if scopes.cancelled() => {
            Err(PyKeyboardInterrupt::new_err(SCOPE_CANCELLED))
        }
        Ok(result) => result.map_err(to_py),
        Err(panic) => Err(internal_error(panic.as_ref(), call)),
    }
}

/// The worker thread's stack: the main thread's usual 8 MiB, not the 2 MiB default
/// of spawned threads, so that the work sees the stack it would have had inline.
const WORKER_STACK: usize = 8 << 20;

/// `fsapio._fsapio.CancelScope()`: Ctrl-C for the native calls of threads that cannot
/// see signals (only the main thread runs Python's signal handlers).
///
/// A thread enters a scope with `with scope:`; every interruptible native call the
/// thread makes inside it ([`run_interruptible`], [`run_interruptible_here`]) stops at
/// its next step with `KeyboardInterrupt` once `scope.cancel()` is called from any
/// thread. Cancellation is sticky: a call that *starts* after `cancel()` — a pool
/// thread that was still building its scenario, or waiting on a lock, when Ctrl-C came
/// — raises at once instead of running to its end. (The first design bumped a global
/// epoch that only the calls already running saw; such a late call then flew its whole
/// run, and the sweep's `shutdown(wait=True)` waited minutes for it.) Scopes nest; one
/// scope may be entered by many threads at once.
#[pyclass(module = "fsapio._fsapio", frozen)]
pub(crate) struct CancelScope {
    cancelled: Arc<AtomicBool>,
}

#[pymethods]
impl CancelScope {
    #[new]
    fn new() -> Self {
        Self { cancelled: Arc::new(AtomicBool::new(false)) }
    }

    /// Stops every interruptible call in the scope now and every one started later.
    fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether [`CancelScope::cancel`] has been called.
    #[getter]
    fn cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        let flag = Arc::clone(&slf.get().cancelled);
        ENTERED.with(|entered| entered.borrow_mut().push(flag));
        slf
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&self, _exc: &Bound<'_, PyTuple>) -> bool {
        ENTERED.with(|entered| {
            let mut entered = entered.borrow_mut();
            if let Some(k) = entered.iter().rposition(|flag| Arc::ptr_eq(flag, &self.cancelled)) {
                entered.remove(k);
            }
        });
        false
    }

    fn __repr__(&self) -> String {
        format!("CancelScope(cancelled={})", if self.cancelled() { "True" } else { "False" })
    }
}

thread_local! {
    /// The flags of the [`CancelScope`]s this thread is inside, innermost last.
    static ENTERED: RefCell<Vec<Arc<AtomicBool>>> = const { RefCell::new(Vec::new()) };
}

/// The scopes a call was made in, taken on the calling thread when it starts (the
/// work itself runs on other threads, which have no scopes of their own).
struct EnteredScopes(Vec<Arc<AtomicBool>>);

impl EnteredScopes {
    fn of_this_thread() -> Self {
        Self(ENTERED.with(|entered| entered.borrow().clone()))
    }

    /// One atomic load per scope entered (usually none or one): cheap enough for a poll
    /// once per simulation step.
    fn cancelled(&self) -> bool {
        self.0.iter().any(|flag| flag.load(Ordering::Relaxed))
    }
}

/// Runs `work` with the GIL held (it calls back into Python, e.g. a cost function),
/// turning a panic into [`InternalError`](crate::errors::InternalError) that names `call`; Python errors pass
/// through unchanged.
pub(crate) fn run_attached<T, F>(call: impl FnOnce() -> String, work: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T>,
{
    catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|panic| Err(internal_error(panic.as_ref(), call)))
}
