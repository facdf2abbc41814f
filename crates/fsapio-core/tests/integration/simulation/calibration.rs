//! The calibration reports a step to its options' progress and asks their `Cancel` once
//! per step of every flight, as many times as `calibration_steps` says (the binding's
//! progress bar counts on it), and neither changes anything in the frame.

use fsapio_core::safety::score_scale::Calibration;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::frame::calibrate::{calibrate, calibration_steps};
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::Cancel;
use std::sync::atomic::{AtomicU64, Ordering};

/// The steps reported, the cancel polls, and the frame.
fn polls_and_frame(scenario: &Scenario) -> (u64, u64, fsapio_core::SafetyModel) {
    let (reported, polls) = (AtomicU64::new(0), AtomicU64::new(0));
    let report = || {
        reported.fetch_add(1, Ordering::Relaxed);
    };
    let count = || {
        polls.fetch_add(1, Ordering::Relaxed);
        false
    };
    let options =
        RunOptions { progress: Some(&report), ..RunOptions::default() }.cancelled_by(Cancel::new(&count));
    let model = calibrate(scenario, &options).unwrap();
    (reported.load(Ordering::Relaxed), polls.load(Ordering::Relaxed), model)
}

#[test]
fn every_calibration_reports_and_polls_once_per_step_of_every_flight() {
    let mut short_circle = Scenario::antipodal(12, 150.0, 1, 0.0);
    short_circle.sim.duration = 15.0;
    let mut paper_short = Scenario::paper(3, 1.0);
    paper_short.sim.duration = 20.0;
    for base in [short_circle, paper_short] {
        for calibration in [Calibration::DangerWeighted, Calibration::DangerAnchored, Calibration::ApfRange] {
            let mut scenario = base.clone();
            scenario.safety.calibration = calibration;
            let expected = calibration_steps(&scenario);
            let steps = (scenario.sim.duration / scenario.sim.dt).round() as u64;
            assert!(expected >= steps, "{calibration:?}: {expected} < one flight's {steps}");
            if calibration == Calibration::ApfRange {
                assert_eq!(expected, steps);
            }
            let (reported, polls, model) = polls_and_frame(&scenario);
            assert_eq!((reported, polls), (expected, expected), "{:?} {calibration:?}", scenario.name);
            assert_eq!(
                model,
                calibrate(&scenario, &RunOptions::default()).unwrap(),
                "{:?} {calibration:?}",
                scenario.name
            );
        }
    }
}

#[test]
fn an_invalid_scenario_counts_no_steps() {
    let mut scenario = Scenario::antipodal(4, 100.0, 1, 0.0);
    scenario.sim.dt = -1.0;
    assert_eq!(calibration_steps(&scenario), 0);
    assert!(calibrate(&scenario, &RunOptions::default()).is_err());
}
