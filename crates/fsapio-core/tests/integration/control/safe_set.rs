//! The optimiser plans inside the safety filter's set (docs/method.md §4b): the
//! look-ahead sees the half-spaces the filter projects on, a command it calls inside
//! passes the filter unchanged, and with the filter on the refined command of a drone
//! lies inside whenever the filter leaves room on the command's sphere; the deadlock
//! rule turns a blocked drone to the right of its blocker and gets it home.

use fsapio_core::control::controller::{Apf, Controller};
use fsapio_core::control::deadlock::{blocking_normal, right_hand_detour};
use fsapio_core::control::lookahead::LookAhead;
use fsapio_core::control::registry::controller_by_name;
use fsapio_core::control::safe_set::{SafeSet, INSIDE_TOLERANCE};
use fsapio_core::filter::solve;
use fsapio_core::math::{clip_norm, fibonacci_sphere};
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Drones from (start, goal, radius), each its own group, at rest.
fn scenario(drones: &[(Vector, Vector, f64)], margin: f64) -> Scenario {
    let groups = drones
        .iter()
        .enumerate()
        .map(|(k, (start, goal, _))| Group {
            start: *start,
            goal: *goal,
            cruise_speed: 10.0,
            members: vec![k],
            slots: vec![Vector::zeros()],
        })
        .collect();
    let positions = drones.iter().map(|d| d.0).collect();
    let mut s = Scenario::new("constructed", positions, vec![Vector::zeros(); drones.len()], groups, vec![]);
    s.radii = drones.iter().map(|d| Some(d.2)).collect();
    s.filter.margin = margin;
    s.filter.cbf = true;
    s.metrics.arrival_tolerance = 2.0;
    s
}

/// Every drone pushed straight at its target, damped (1 s⁻¹), at up to a_max: a
/// controller that avoids nothing, so that the filter has work.
fn straight(sim: &Simulation<'_>) -> Vec<Vector> {
    let ctx = sim.context();
    (0..ctx.positions.len())
        .map(|i| {
            let to = ctx.targets[i] - ctx.positions[i];
            clip_norm(to * 2.0 - ctx.velocities[i], ctx.limits.a_max)
        })
        .collect()
}

fn crossing(margin: f64) -> Scenario {
    // Six drones of different sizes crossing a 60 m square: their routes meet in the middle.
    let at = |x: f64, y: f64| Vector::new(x, y, 50.0);
    scenario(
        &[
            (at(0.0, 0.0), at(60.0, 60.0), 3.0),
            (at(60.0, 60.0), at(0.0, 0.0), 5.0),
            (at(60.0, 0.0), at(0.0, 60.0), 2.0),
            (at(0.0, 60.0), at(60.0, 0.0), 6.0),
            (at(30.0, -10.0), at(30.0, 70.0), 4.0),
            (at(-10.0, 30.0), at(70.0, 30.0), 2.5),
        ],
        margin,
    )
}

#[test]
fn a_command_the_safe_set_calls_inside_passes_the_filter_unchanged() {
    // Commands that avoid nothing, through the filter: at every step the look-ahead's
    // half-spaces say which commands the filter changes.
    for margin in [1.0, 13.0] {
        let s = crossing(margin);
        let apf = Apf { params: s.apf };
        let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
        let (mut agree, mut acted) = (0, 0);
        for _ in 0..400 {
            let out = straight(&sim);
            let predicted: Vec<bool> = {
                let ctx = sim.context();
                let filter = ctx.filter.expect("filter.cbf is set");
                (0..out.len())
                    .map(|i| {
                        SafeSet::of(&ctx, i, &filter).violation(&out[i], ctx.limits.a_max) > INSIDE_TOLERANCE
                    })
                    .collect()
            };
            sim.set_accelerations_filtered(&out, true).unwrap();
            sim.step();
            for (p, a) in predicted.iter().zip(sim.filter_active()) {
                assert_eq!(*p, a, "margin {margin}: the safe set and the filter disagree");
                agree += 1;
                acted += usize::from(a);
            }
        }
        assert!(acted > 20 && agree > acted, "margin {margin}: the filter acted {acted} times");
    }
}

#[test]
fn with_the_filter_on_the_optimiser_picks_a_direction_inside_the_safe_set() {
    // The state flown by commands that avoid nothing; at each step fsa-pio's commands
    // for it (filter on) are checked against the filter's set.
    let s = crossing(13.0);
    let apf = Apf { params: s.apf };
    let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
    let fsa_pio = controller_by_name("fsa-pio", s.apf, &s.optimiser).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut out = vec![Vector::zeros(); s.positions.len()];
    let mut apf_out = vec![Vector::zeros(); s.positions.len()];
    let mut exercised = 0;
    for step in 0..300 {
        let drive = straight(&sim);
        if step % 3 == 0 {
            let ctx = sim.context();
            let filter = ctx.filter.unwrap();
            fsa_pio.accelerations(&ctx, &mut rng, &mut out);
            apf.accelerations(&ctx, &mut rng, &mut apf_out);
            for i in 0..out.len() {
                let set = SafeSet::of(&ctx, i, &filter);
                let magnitude = clip_norm(out[i], ctx.limits.a_max).norm();
                // Room on the command's sphere: some of 400 directions inside and free
                // of predicted conflict (those rank below every other one).
                let look = LookAhead::new(&ctx, i, s.optimiser.horizon)
                    .with_conflict_horizon(s.optimiser.trigger_horizon);
                let room = fibonacci_sphere(400).iter().any(|u| {
                    let a = u * magnitude;
                    let (p1, v1) = look.predicted_state(&a);
                    set.violation(&a, ctx.limits.a_max) <= INSIDE_TOLERANCE
                        && look.collision_term(&p1, &v1) == 0.0
                });
                if room && set.violation(&apf_out[i], ctx.limits.a_max) > INSIDE_TOLERANCE {
                    exercised += 1;
                    assert!(
                        set.violation(&out[i], ctx.limits.a_max) <= INSIDE_TOLERANCE,
                        "step {step}, drone {i}: the refined command lies outside the filter's set"
                    );
                }
            }
        }
        sim.set_accelerations_filtered(&drive, true).unwrap();
        sim.step();
    }
    assert!(exercised > 5, "the situation is not exercised ({exercised})");
}

#[test]
fn the_ranked_cost_charges_every_command_the_filter_would_change() {
    let s = crossing(13.0);
    let apf = Apf { params: s.apf };
    let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..8 {
        for _ in 0..25 {
            let drive = straight(&sim);
            sim.set_accelerations_filtered(&drive, true).unwrap();
            sim.step();
        }
        let ctx = sim.context();
        let filter = ctx.filter.unwrap();
        for i in 0..s.positions.len() {
            let set = SafeSet::of(&ctx, i, &filter);
            let mut look = LookAhead::new(&ctx, i, 1.0)
                .with_cost(fsapio_core::control::lookahead::CostKind::Ranked, 0.5)
                .with_conflict_horizon(3.0);
            let offset = look.collision_offset();
            look = look.with_safe_set(set.constraints.clone());
            let (mut worst_inside, mut best_outside) = (f64::NEG_INFINITY, f64::INFINITY);
            for u in fibonacci_sphere(300) {
                let a = u * 10.0;
                let (p1, v1) = look.predicted_state(&a);
                if look.collision_term(&p1, &v1) > 0.0 {
                    continue;
                }
                let cost = look.cost(&a);
                if set.violation(&a, 10.0) > INSIDE_TOLERANCE {
                    outside += 1;
                    assert!(cost >= offset, "{cost} below the offset {offset}");
                    best_outside = best_outside.min(cost);
                } else {
                    inside += 1;
                    assert_eq!(look.safe_set_term(&a), 0.0);
                    worst_inside = worst_inside.max(cost);
                }
            }
            assert!(worst_inside < best_outside, "{worst_inside} inside against {best_outside} outside");
        }
    }
    assert!(inside > 0 && outside > 0, "{inside} inside, {outside} outside");
}

/// A damped spring that holds drone `i` at its target (1 s⁻², 2 s⁻¹).
fn hold_at_goal(sim: &Simulation<'_>, i: usize) -> Vector {
    let ctx = sim.context();
    (ctx.targets[i] - ctx.positions[i]) - ctx.velocities[i] * 2.0
}

/// Drone 0 at rest 30 m behind drone 1, which sits on its goal, right on drone 0's
/// route: the filter holds drone 0 at D_s behind drone 1 unless it goes round.
fn blocked(margin: f64) -> Scenario {
    let at = |x: f64, y: f64| Vector::new(x, y, 50.0);
    let mut s = scenario(&[(at(0.0, 0.0), at(60.0, 0.0), 4.0), (at(30.0, 0.0), at(30.0, 0.0), 4.0)], margin);
    s.sim.duration = 60.0;
    s
}

/// Two drones head-on, each one's goal at the other's start, pushed straight at their
/// goals through the filter, with or without the right-hand rule; the least separation,
/// the largest final distance to a goal and the first blocking normal the rule saw.
fn head_on(rule: bool) -> (f64, f64, Option<(Vector, Vector)>) {
    let at = |x: f64| Vector::new(x, 0.0, 50.0);
    let mut s = scenario(&[(at(0.0), at(80.0), 3.0), (at(80.0), at(0.0), 3.0)], 13.0);
    s.sim.duration = 60.0;
    let apf = Apf { params: s.apf };
    let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
    let (mut least, mut first) = (f64::INFINITY, None);
    for _ in 0..sim.total_steps() {
        let mut out = straight(&sim);
        if rule {
            let ctx = sim.context();
            let filter = ctx.filter.unwrap();
            for (i, a) in out.iter_mut().enumerate() {
                let set = SafeSet::of(&ctx, i, &filter);
                if let Some(normal) = blocking_normal(&ctx, i, a, &set.constraints, &set.partners) {
                    let turned = right_hand_detour(a, &normal);
                    first.get_or_insert((normal, solve(turned, &set.constraints, 10.0).point));
                    *a = turned;
                }
            }
        }
        sim.set_accelerations_filtered(&out, true).unwrap();
        sim.step();
        let p = sim.positions();
        least = least.min((p[0] - p[1]).norm());
    }
    let p = sim.positions();
    let worst = (p[0] - at(80.0)).norm().max((p[1] - at(0.0)).norm());
    (least, worst, first)
}

#[test]
fn the_right_hand_rule_resolves_a_head_on_deadlock_in_the_plane() {
    // Without the rule the filter holds the pair at D_s = 19 m on the line of centres.
    let (_, stuck, _) = head_on(false);
    assert!(stuck > 20.0, "without the rule the pair is not deadlocked: {stuck:.1} m from a goal");
    let (least, worst, first) = head_on(true);
    let (normal, filtered) = first.expect("the rule saw the deadlock");
    assert!(normal.x > 0.99, "drone 0's blocker lies ahead (+x): {normal:?}");
    assert!(filtered.y < -0.1, "drone 0 turns right (−y for a +x route): {filtered:?}");
    assert!(filtered.z.abs() < 1e-12, "the rule stays in the horizontal plane: {filtered:?}");
    assert!(worst < 2.0, "with the rule both arrive: {worst:.2} m from a goal");
    assert!(least > 19.0 - 0.13, "the filter kept D_s = 19 m: {least:.3}");
}

#[test]
fn a_drone_whose_goal_lies_inside_its_blockers_separation_is_not_turned() {
    // Drone 1 parks 10 m from drone 0's goal, inside D_s = 4 + 4 + 13: no turn helps.
    let at = |x: f64, y: f64| Vector::new(x, y, 50.0);
    let s = scenario(&[(at(0.0, 0.0), at(40.0, 0.0), 4.0), (at(50.0, 0.0), at(50.0, 0.0), 4.0)], 13.0);
    let apf = Apf { params: s.apf };
    let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
    for _ in 0..800 {
        let ctx = sim.context();
        let filter = ctx.filter.unwrap();
        let nominal = Vector::new(5.0, 0.0, 0.0);
        let set = SafeSet::of(&ctx, 0, &filter);
        assert!(blocking_normal(&ctx, 0, &nominal, &set.constraints, &set.partners).is_none());
        let hold = hold_at_goal(&sim, 1);
        sim.set_accelerations_filtered(&[nominal, hold], true).unwrap();
        sim.step();
    }
    let gap = (sim.positions()[0] - sim.positions()[1]).norm();
    assert!(gap > 20.0 && gap < 21.5, "drone 0 waits at D_s = 21 m: {gap}");
}

#[test]
fn fsa_pio_with_the_filter_gets_past_a_parked_drone() {
    for margin in [1.0, 13.0] {
        let s = blocked(margin);
        let ctrl = controller_by_name("fsa-pio", s.apf, &s.optimiser).unwrap();
        let mut sim =
            Simulation::new(&s, ctrl.as_ref(), calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
        let mut least = f64::INFINITY;
        for _ in 0..sim.total_steps() {
            sim.step();
            let p = sim.positions();
            least = least.min((p[0] - p[1]).norm());
        }
        let to_goal = (sim.positions()[0] - Vector::new(60.0, 0.0, 50.0)).norm();
        assert!(to_goal < 2.0, "margin {margin}: drone 0 ends {to_goal:.1} m from its goal");
        assert!(least >= 8.0 + margin - 0.13, "margin {margin}: the pair came to {least:.2} m");
    }
}
