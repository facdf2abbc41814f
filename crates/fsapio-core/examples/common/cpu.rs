//! CPU time for the examples' timings (shared through `#[path]`: a file here is no
//! example of its own).

/// The CPU time of every thread of this process so far, s (Linux: the first field of
/// `/proc/self/task/*/schedstat`, in ns; 0 elsewhere).
pub fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return 0.0 };
    let nanoseconds: u64 = tasks
        .flatten()
        .filter_map(|task| std::fs::read_to_string(task.path().join("schedstat")).ok())
        .filter_map(|line| line.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    nanoseconds as f64 * 1e-9
}
