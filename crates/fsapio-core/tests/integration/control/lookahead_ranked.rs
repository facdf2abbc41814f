//! The ranked look-ahead cost (SPEC.md §4 "Repairs"): a direction predicted to come into
//! conflict within the horizon costs more than every direction that does not.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::lookahead::{CostKind, LookAhead, COLLISION_OFFSET};
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::calibration::calibrate;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

/// `n` unit directions on a Fibonacci sphere.
fn fibonacci_sphere(n: usize) -> Vec<Vector> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            Vector::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Drone 0 at the origin flying +x at 10 m/s, the others placed around it.
fn situation(others: &[(Vector, Vector)]) -> Scenario {
    let mut positions = vec![Vector::new(0.0, 0.0, 60.0)];
    let mut velocities = vec![Vector::new(10.0, 0.0, 0.0)];
    for (p, v) in others {
        positions.push(Vector::new(0.0, 0.0, 60.0) + p);
        velocities.push(*v);
    }
    let groups = positions
        .iter()
        .enumerate()
        .map(|(k, p)| Group {
            start: *p,
            goal: p + Vector::new(500.0, 0.0, 0.0),
            cruise_speed: 10.0,
            members: vec![k],
            slots: vec![Vector::zeros()],
        })
        .collect();
    Scenario::new("constructed", positions, velocities, groups, vec![])
}

#[test]
fn a_conflicting_direction_ranks_below_every_conflict_free_one() {
    // A drone ahead, one crossing, one closing from the side: some of the 400 directions
    // at full thrust run into conflict within the horizon, others do not.
    let cases = [
        vec![(Vector::new(25.0, 0.0, 0.0), Vector::zeros())],
        vec![(Vector::new(30.0, 0.0, 0.0), Vector::new(-5.0, 0.0, 0.0))],
        vec![
            (Vector::new(20.0, 20.0, 0.0), Vector::new(0.0, -10.0, 0.0)),
            (Vector::new(0.0, -22.0, 0.0), Vector::zeros()),
        ],
        vec![
            (Vector::new(24.0, 0.0, 0.0), Vector::zeros()),
            (Vector::new(0.0, 24.0, 0.0), Vector::zeros()),
            (Vector::new(0.0, 0.0, 24.0), Vector::new(0.0, 0.0, -3.0)),
            (Vector::new(-24.0, 0.0, 0.0), Vector::new(10.0, 0.0, 0.0)),
        ],
    ];
    let directions = fibonacci_sphere(400);
    for (case, others) in cases.iter().enumerate() {
        let scenario = situation(others);
        let apf = Apf { params: scenario.apf };
        let sim = Simulation::new(&scenario, &apf, calibrate(&scenario).unwrap(), 0).unwrap();
        let ctx = sim.context();
        let a_max = scenario.sim.a_max;
        let mut look = LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, 1.0);
        let (mut worst_free, mut best_conflict) = (f64::NEG_INFINITY, f64::INFINITY);
        for u in &directions {
            let a = u * a_max;
            let cost = look.cost(&a);
            let (p1, v1) = look.predicted_state(&a);
            if look.collision_term(&p1, &v1) > 0.0 {
                assert!(cost >= COLLISION_OFFSET);
                best_conflict = best_conflict.min(cost);
            } else {
                assert!(cost > 0.0 && cost < COLLISION_OFFSET, "{cost}");
                worst_free = worst_free.max(cost);
            }
        }
        assert!(best_conflict.is_finite() && worst_free.is_finite(), "case {case} is not mixed");
        assert!(worst_free < best_conflict, "case {case}: {worst_free} vs {best_conflict}");
        // Flying straight on into the drone ahead is predicted to conflict.
        let (p1, v1) = look.predicted_state(&Vector::new(a_max, 0.0, 0.0));
        if case < 2 {
            assert!(look.collision_term(&p1, &v1) > 0.0);
        }
    }
}

#[test]
fn the_ranked_cost_is_not_flat_where_the_clipped_score_is() {
    // In the crowd, directions whose clipped score is equal are still told apart.
    let scenario = Scenario::antipodal(16, 150.0, 3, 0.0);
    let apf = Apf { params: scenario.apf };
    let mut sim = Simulation::new(&scenario, &apf, calibrate(&scenario).unwrap(), 0).unwrap();
    for _ in 0..600 {
        sim.step();
    }
    let ctx = sim.context();
    let directions = fibonacci_sphere(200);
    let mut look = LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, 0.0);
    let ranked: Vec<f64> = directions.iter().map(|u| look.cost(&(u * 10.0))).collect();
    let distinct = {
        let mut r = ranked.clone();
        r.sort_by(f64::total_cmp);
        r.dedup();
        r.len()
    };
    assert!(distinct > 150, "{distinct} distinct costs of 200");
    assert_eq!("score".parse::<CostKind>().unwrap(), CostKind::Score);
    assert!("flat".parse::<CostKind>().unwrap_err().to_string().contains("optimiser.cost"));
}

#[test]
fn the_collision_term_sees_a_conflict_beyond_the_horizon_within_the_conflict_horizon() {
    // Head-on at 20 m/s closing, 50 m apart: coasting, 30 m apart after H = 1 s (no
    // conflict yet), inside the 15 m conflict distance after 2.5 s.
    let scenario = situation(&[(Vector::new(50.0, 0.0, 0.0), Vector::new(-10.0, 0.0, 0.0))]);
    let apf = Apf { params: scenario.apf };
    let sim = Simulation::new(&scenario, &apf, calibrate(&scenario).unwrap(), 0).unwrap();
    let ctx = sim.context();
    let coast = Vector::zeros();
    let within_h = LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, 0.0);
    let (p1, v1) = within_h.predicted_state(&coast);
    assert_eq!(within_h.collision_term(&p1, &v1), 0.0);
    let within_tc = LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, 0.0).with_conflict_horizon(3.0);
    let term = within_tc.collision_term(&p1, &v1);
    // Closest approach 0 m at 2.5 s: depth (15 − 0)/15 = 1 on top of the offset.
    assert!((term - (COLLISION_OFFSET + 1.0)).abs() < 1e-9, "{term}");
    // Turning hard sideways is conflict-free over the whole conflict horizon and so
    // ranks below coasting.
    let mut look = within_tc.clone();
    let side = Vector::new(0.0, scenario.sim.a_max, 0.0);
    assert!(look.cost(&side) < look.cost(&coast));
}
