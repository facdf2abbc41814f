//! The step loop reuses its memory: after the first steps, a simulation step allocates
//! no memory that grows with the swarm. A counting global allocator (this test binary
//! only) measures the bytes requested during steps of fsa-apf runs of the dense
//! crossing (`Scenario::dense_crossing`) at two sizes, both above the parallel threshold.
//!
//! What may still be allocated, and is allowed here: a small scratch per rayon task
//! (the scoring's, M floats), and a buffer that grows when the swarm gets denser (more
//! neighbour entries or conflict pairs than any step before) — amortised, like any
//! `Vec`. Measured (2 threads): about 2 KB per step at 4 000 drones; at 16 000, 69 KB per
//! step on average over steps 11–30, all of it two buffers growing once as the crossing
//! densifies. Before the buffers were reused a step allocated about 200 bytes per drone.

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static BYTES: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        BYTES.fetch_add(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes requested per step over 20 steps (steps 11–30: after warm-up, and spanning
/// two of the every-10-steps swarm-metric samples).
fn bytes_per_step(n: usize) -> usize {
    let scenario = Scenario::dense_crossing(n, 1);
    let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
    // The frame fitted on the initial snapshot (calibrating runs the whole scenario).
    let frame = snapshot_frame(&scenario).unwrap();
    let mut sim = Simulation::new(&scenario, controller.as_ref(), frame, 0).unwrap();
    for _ in 0..10 {
        sim.step();
    }
    let before = BYTES.load(Ordering::Relaxed);
    for _ in 0..20 {
        sim.step();
    }
    (BYTES.load(Ordering::Relaxed) - before) / 20
}

#[test]
fn a_step_allocates_nothing_that_grows_with_the_swarm() {
    let (small, large) = (bytes_per_step(4_000), bytes_per_step(16_000));
    // The per-step state is ~200 bytes per drone (the neighbour lists alone are 10 × 20
    // bytes), which every step allocated before the buffers were reused. Allow 2 bytes
    // per drone on average (growth) plus a fixed 64 KiB.
    for (n, bytes) in [(4_000, small), (16_000, large)] {
        assert!(bytes <= 2 * n + 65_536, "{n} drones: {bytes} bytes allocated per step");
    }
    println!("bytes allocated per step: {small} at 4 000 drones, {large} at 16 000");
}
