//! The ranked look-ahead cost (docs/method.md §4 "Repairs"): a direction predicted to come into
//! conflict within the horizon costs more than every direction that does not.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::lookahead::{CostKind, LookAhead, COLLISION_OFFSET};
use fsapio_core::math::fibonacci_sphere;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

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
        let sim = Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0)
            .unwrap();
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
    let mut sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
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
    let sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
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

#[test]
fn with_a_risk_ceiling_progress_does_not_buy_risk() {
    // Drone 0 flies +x toward its goal with a neighbour 40 m ahead and slightly to the
    // side: flying on toward the goal gains progress but closes on the neighbour, the
    // safest direction turns away and loses progress. With
    // the ceiling q̄ = q(a), any direction u predicted riskier than a costs at least
    // f(a) + (q_u − q̄) + (C_u − C_a) − w_p (g_a − g_u) + w_p ≥ f(a) + (q_u − q̄) + ΔC:
    // progress cannot pay for the extra risk.
    let scenario = situation(&[
        (Vector::new(-35.0, 6.0, 0.0), Vector::zeros()),
        (Vector::new(-30.0, -25.0, 0.0), Vector::new(4.0, 0.0, 0.0)),
    ]);
    let apf = Apf { params: scenario.apf };
    let sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
    let ctx = sim.context();
    let a_max = scenario.sim.a_max;
    let weight = 0.5;
    let directions = fibonacci_sphere(400);
    let mut plain = LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, weight);
    // The reference: the safest conflict-free direction (lowest q), as a^APF would be
    // when the field points away from the neighbours.
    let mut reference = None;
    let mut safest = f64::INFINITY;
    for u in &directions {
        let a = u * a_max;
        let (p1, v1) = plain.predicted_state(&a);
        let q = plain.squashed_score(&a);
        if plain.collision_term(&p1, &v1) == 0.0 && q < safest {
            (reference, safest) = (Some(a), q);
        }
    }
    let reference = reference.unwrap();
    let ceiling = plain.squashed_score(&reference);
    let mut guarded =
        LookAhead::new(&ctx, 0, 1.0).with_cost(CostKind::Ranked, weight).with_risk_ceiling(ceiling);
    // The reference itself sits at the ceiling: the guard leaves its cost unchanged.
    assert_eq!(guarded.cost(&reference), plain.cost(&reference));
    let (p_ref, v_ref) = plain.predicted_state(&reference);
    let reference_collision = plain.collision_term(&p_ref, &v_ref);
    let (mut riskier, mut cheaper_without_guard) = (0, 0);
    for u in &directions {
        let a = u * a_max;
        let q = plain.squashed_score(&a);
        let (p1, v1) = plain.predicted_state(&a);
        let collision = plain.collision_term(&p1, &v1);
        let (f_plain, f_guarded) = (plain.cost(&a), guarded.cost(&a));
        if q > ceiling {
            riskier += 1;
            if f_plain < plain.cost(&reference) {
                cheaper_without_guard += 1;
            }
            // Lower bound of the doc comment, conflict terms compared on equal offsets.
            let delta_c = (collision - if collision > 0.0 { COLLISION_OFFSET } else { 0.0 })
                - (reference_collision - if reference_collision > 0.0 { COLLISION_OFFSET } else { 0.0 });
            if collision == 0.0 && reference_collision == 0.0 {
                assert!(f_guarded >= guarded.cost(&reference) + (q - ceiling) + delta_c - 1e-12);
                assert!(f_guarded > guarded.cost(&reference), "a riskier direction won on progress");
            }
            assert!((f_guarded - f_plain - (weight + q - ceiling)).abs() < 1e-9 || collision > 0.0);
        } else {
            // No guard at or below the ceiling.
            if collision == 0.0 {
                assert_eq!(f_guarded, f_plain);
            }
        }
        // A predicted conflict still ranks below every conflict-free direction.
        if collision > 0.0 {
            assert!(f_guarded >= guarded.collision_offset());
        } else {
            assert!(f_guarded < guarded.collision_offset(), "{f_guarded}");
        }
    }
    // The situation is not vacuous: some riskier direction beat the reference on
    // progress without the guard.
    assert!(riskier > 0 && cheaper_without_guard > 0, "{riskier} riskier, {cheaper_without_guard} cheaper");
}

#[test]
fn the_collision_term_flags_every_arc_that_comes_into_conflict() {
    // Drone 0 at 10 m/s along +x; a neighbour 10 m ahead and 13 m aside flies −x at
    // 10 m/s. For 2 000 commands (directions × magnitudes up to a_max) the relative arc
    // over H, n(t) = q + v_j t − (v t + ½ a t²) (no speed clip at these speeds: |v'| ≤
    // √(10² + 10²) < v_max), is sampled finely: when it comes within the conflict
    // distance D, the collision term (conflict horizon T_c = H) must say so. The chord
    // of the relative motion misses some of these conflicts (a push away from the
    // neighbour bends the arc toward it, by up to a_max H²/8 at mid-horizon): the
    // margin the term adds.
    let (neighbour, neighbour_velocity) = (Vector::new(10.0, 13.0, 0.0), Vector::new(-10.0, 0.0, 0.0));
    let scenario = situation(&[(neighbour, neighbour_velocity)]);
    let apf = Apf { params: scenario.apf };
    let sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
    let ctx = sim.context();
    let a_max = scenario.sim.a_max;
    let d_conf = scenario.metrics.conflict_distance;
    let horizon = 1.0;
    let look =
        LookAhead::new(&ctx, 0, horizon).with_cost(CostKind::Ranked, 0.5).with_conflict_horizon(horizon);
    assert!((look.chord_bend() - a_max * horizon * horizon / 8.0).abs() < 1e-12);
    let v = Vector::new(10.0, 0.0, 0.0);
    let (mut arc_conflicts, mut missed_by_the_chord) = (0, 0);
    for (k, u) in fibonacci_sphere(500).iter().enumerate() {
        for scale in [0.25, 0.5, 0.75, 1.0] {
            let a = u * a_max * scale;
            let relative = |t: f64| neighbour + neighbour_velocity * t - (v * t + a * (0.5 * t * t));
            let arc =
                (0..=400).map(|s| relative(horizon * s as f64 / 400.0).norm()).fold(f64::INFINITY, f64::min);
            if arc >= d_conf {
                continue;
            }
            arc_conflicts += 1;
            let (p1, v1) = look.predicted_state(&a);
            assert!(look.collision_term(&p1, &v1) > 0.0, "direction {k} × {scale}: arc {arc:.3} m");
            // The chord of the relative motion, from n(0) to n(H).
            let (start, end) = (relative(0.0), relative(horizon));
            let dn = end - start;
            let t = (-start.dot(&dn) / dn.norm_squared()).clamp(0.0, 1.0);
            if (start + dn * t).norm() >= d_conf {
                missed_by_the_chord += 1;
            }
        }
    }
    assert!(arc_conflicts > 100, "{arc_conflicts}");
    assert!(missed_by_the_chord > 0, "the chord alone flagged every arc conflict");
}
