//! The ranked cost's score term is on the zones' scale: the unclipped predicted score
//! is the frame's own score (its score map, when it has one) inside the frame's fitted
//! range, and continues it monotonically beyond.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::lookahead::{unclipped_normalise, CostKind, LookAhead};
use fsapio_core::math::fibonacci_sphere;
use fsapio_core::safety::score_scale::Calibration;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;

/// A crowded moment of the antipodal circle, in the default (danger-weighted) frame or
/// in `calibration`'s.
fn crowd(calibration: Calibration) -> (Scenario, fsapio_core::safety::model::SafetyModel) {
    let mut scenario = Scenario::antipodal(16, 150.0, 3, 0.0);
    scenario.safety.calibration = calibration;
    let model = calibrate(&scenario, &RunOptions::default()).unwrap();
    (scenario, model)
}

#[test]
fn the_unclipped_score_is_the_zones_score_inside_the_unit_interval() {
    for calibration in [Calibration::DangerWeighted, Calibration::DangerAnchored, Calibration::ApfRange] {
        let (scenario, model) = crowd(calibration);
        let with_map = !model.score_map.is_empty();
        let apf = Apf { params: scenario.apf };
        let mut sim = Simulation::new(&scenario, &apf, model.clone(), 0).unwrap();
        let (mut inside, mut steps) = (0, 0);
        while inside < 50 && steps < 1200 {
            for _ in 0..40 {
                sim.step();
            }
            steps += 40;
            let ctx = sim.context();
            for i in 0..scenario.positions.len() {
                let mut look = LookAhead::new(&ctx, i, 1.0).with_cost(CostKind::Ranked, 0.5);
                for u in fibonacci_sphere(24) {
                    let a = u * 10.0;
                    let zones_score = look.score(&a);
                    let unclipped = look.unclipped_score(&a);
                    let mut scratch = vec![0.0; model.n_features];
                    let raw = model.raw_score_with(look.predicted_row(&a), &mut scratch);
                    let (low, high) = match (model.score_map.first(), model.score_map.last()) {
                        (Some(first), Some(last)) => (first[0], last[0]),
                        _ => (model.score_min, model.score_max),
                    };
                    if raw >= low && raw <= high {
                        inside += usize::from(zones_score > 0.0 && zones_score < 1.0);
                        assert!(
                            (unclipped - zones_score).abs() < 1e-12,
                            "{calibration:?} (map: {with_map}): unclipped {unclipped} against the zones' {zones_score}"
                        );
                    } else if raw < low {
                        assert!(unclipped < zones_score, "{calibration:?}: {unclipped} below the range");
                    } else {
                        assert!(unclipped > zones_score, "{calibration:?}: {unclipped} above the range");
                    }
                }
            }
        }
        assert!(inside >= 50, "{calibration:?}: only {inside} predicted scores strictly inside (0, 1)");
    }
}

#[test]
fn the_continuation_beyond_the_map_is_strictly_increasing() {
    let (_, model) = crowd(Calibration::DangerWeighted);
    assert!(!model.score_map.is_empty(), "the default frame has a score map");
    let first = model.score_map[0][0];
    let last = model.score_map[model.score_map.len() - 1][0];
    let width = last - first;
    let mut previous = f64::NEG_INFINITY;
    for k in 0..=200 {
        let raw = first - 2.0 * width + 5.0 * width * f64::from(k) / 200.0;
        let s = unclipped_normalise(&model, raw);
        assert!(s.is_finite());
        if raw < first || raw > last {
            assert!(s > previous, "not increasing at raw {raw}: {s} after {previous}");
        } else {
            assert!(s >= previous);
            assert_eq!(s, model.normalise(raw));
        }
        previous = s;
    }
}
