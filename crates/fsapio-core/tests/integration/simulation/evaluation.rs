//! Evaluating a recorded trajectory reproduces what the simulator measured.

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::evaluation::evaluate_trajectory;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::Vector;

fn snapshots(flat: &[f64], n: usize) -> Vec<Vec<Vector>> {
    flat.chunks_exact(3 * n)
        .map(|step| step.chunks_exact(3).map(Vector::from_column_slice).collect())
        .collect()
}

#[test]
fn a_simulated_run_evaluates_to_its_own_metrics_and_scores() {
    let scenario = Scenario::paper(5, 1.0);
    let n = scenario.positions.len();
    let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
    let out = Simulation::new(
        &scenario,
        controller.as_ref(),
        calibrate(&scenario, &RunOptions::default()).unwrap(),
        1,
    )
    .unwrap()
    .run(&RunOptions::every(1))
    .unwrap();
    let rec = &out.recording;
    let (again, metrics) = evaluate_trajectory(
        &scenario,
        &out.safety_model,
        &rec.times,
        &snapshots(&rec.positions, n),
        &snapshots(&rec.velocities, n),
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(metrics, out.metrics);
    assert_eq!(again.scores, rec.scores);
    assert_eq!(again.indicators, rec.indicators);
}

#[test]
fn bad_trajectories_are_rejected() {
    let scenario = Scenario::paper(0, 0.0);
    let model =
        fsapio_core::simulation::frame::calibrate::calibrate(&scenario, &RunOptions::default()).unwrap();
    let p = vec![scenario.positions.clone(); 2];
    let err = evaluate_trajectory(&scenario, &model, &[0.0, 0.0], &p, &p, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("times: must increase strictly"), "{err}");
    let short = vec![scenario.positions[..3].to_vec(); 2];
    let err = evaluate_trajectory(&scenario, &model, &[0.0, 1.0], &short, &short, &RunOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("positions: step 0 has 3 drones; the scenario has 8"), "{err}");
}
