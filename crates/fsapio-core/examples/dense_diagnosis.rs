//! The dense-case study of `benchmarks/FSA_VALUE.md`: small groups of drones of
//! different sizes in a small square, flown by each controller, with a per-drone record
//! of *why* a flight failed (which drones were high-risk and for how long, what the
//! adaptive gains did to the attraction, what PIO chose against the APF command, what
//! the safety filter changed, where a deadlock sits).
//!
//! # The cases (`make_case`)
//! n drones (n ≥ 2) in a square of side `s₀ √n` m, s₀ = 45 (90 m at 4 drones, 110 m at
//! 6, 142 m at 10: the same density at every count), body radii uniform in [2, 8] m,
//! starts and goals uniform in the square at one altitude (50 m), drawn by rejection
//! so that every pair of starts and every pair of goals is at least rᵢ + rⱼ + 1 m apart
//! (1 m: the smallest `filter.margin` the issue measured, so that a filter with that
//! margin can park every drone), all at rest. Each drone is its own group (a carrot
//! flying from its start to its goal at the cruise speed, 10 m/s). Random stream:
//! ChaCha8 seeded with `seed + 1 000 003 n`. A run lasts 8 × the longest straight-line
//! time (`max |gᵢ − sᵢ|/10 m/s`) + 10 s (the start from rest); `metrics.arrival_tolerance`
//! is 2 m.
//!
//! s₀ was chosen on the tuning seeds (0–99) so that plain APF fails a few per cent, as in
//! the table; `DENSE_SIDE=20` gives the squares (40 m at 4 drones, 63 m
//! at 10), where even plain APF jams in most cases (36–92% failed).
//!
//! A flight **fails** when a pair comes closer than rᵢ + rⱼ in 3-D (a collision) or some
//! drone ends more than 2 m from its goal (stuck).
//!
//! # Usage
//! `cargo run --release -p fsapio-core --example dense_diagnosis -- fly COUNTS SEEDS
//! CONTROLLERS [MARGIN]` writes one JSON line per (case, controller) to stdout:
//! COUNTS like `4,6,10`, SEEDS a range `A..B`, CONTROLLERS comma-separated registry
//! names, a `+filter` suffix setting `filter.cbf`; MARGIN sets `filter.margin`, m
//! (default, or `default`: its default). `... -- cases COUNTS SEEDS` writes the cases
//! themselves (for ORCA, `benchmarks/dense_diagnosis.py`). Extra parameters as
//! `KEY=VALUE` arguments after the margin (a few dotted names: `apf.field=paper`,
//! `apf.alpha`, `apf.beta`, `apf.attraction_length`, `apf.k_v`, `apf.k_a`,
//! `filter.braking`, `optimiser.progress_weight`).
//!
//! Every controller of a case is scored in the frame calibrated once on that case
//! ([`calibrate`], what `fsapio.simulate` calibrates by default), so they are compared
//! in one frame.

use fsapio_core::control::apf::ApfParams;
use fsapio_core::control::controller::FsaApf;
use fsapio_core::control::field::apf_acceleration;
use fsapio_core::control::registry::controller_by_name;
use fsapio_core::math::clip_norm;
use fsapio_core::safety::model::SafetyModel;
use fsapio_core::safety::zones::Zone;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde_json::{json, Value};

const ALTITUDE: f64 = 50.0;
const CRUISE: f64 = 10.0;
const TOLERANCE: f64 = 2.0;
/// The window of the end-of-run deadlock record, s.
const LAST_WINDOW: f64 = 5.0;

/// One case.
#[derive(Clone)]
struct Case {
    n: usize,
    seed: u64,
    radii: Vec<f64>,
    starts: Vec<Vector>,
    goals: Vec<Vector>,
}

/// The square's side, m: `s₀ √n` with s₀ = `DENSE_SIDE` (m, default 45; module docs).
fn side(n: usize) -> f64 {
    let s0: f64 = std::env::var("DENSE_SIDE").ok().and_then(|s| s.parse().ok()).unwrap_or(45.0);
    s0 * (n as f64).sqrt()
}

/// Points uniform in the square, pairwise at least rᵢ + rⱼ + 1 m apart.
fn scatter(rng: &mut ChaCha8Rng, radii: &[f64], side: f64) -> Option<Vec<Vector>> {
    let mut points: Vec<Vector> = Vec::new();
    for (i, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..10_000 {
            let p = Vector::new(rng.random_range(0.0..side), rng.random_range(0.0..side), ALTITUDE);
            if points.iter().zip(&radii[..i]).all(|(q, &rj)| (p - q).norm() >= r + rj + 1.0) {
                points.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(points)
}

fn make_case(n: usize, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(1_000_003 * n as u64));
    loop {
        let radii: Vec<f64> = (0..n).map(|_| rng.random_range(2.0..8.0)).collect();
        let Some(starts) = scatter(&mut rng, &radii, side(n)) else { continue };
        let Some(goals) = scatter(&mut rng, &radii, side(n)) else { continue };
        return Case { n, seed, radii, starts, goals };
    }
}

fn straight_time(case: &Case) -> f64 {
    case.starts.iter().zip(&case.goals).map(|(s, g)| (g - s).norm()).fold(0.0, f64::max) / CRUISE
}

fn scenario(case: &Case, margin: Option<f64>, extra: &[(String, f64)]) -> Scenario {
    let groups = (0..case.n)
        .map(|i| Group {
            start: case.starts[i],
            goal: case.goals[i],
            cruise_speed: CRUISE,
            members: vec![i],
            slots: vec![Vector::zeros()],
        })
        .collect();
    let mut s =
        Scenario::new("dense", case.starts.clone(), vec![Vector::zeros(); case.n], groups, Vec::new());
    s.radii = case.radii.iter().map(|&r| Some(r)).collect();
    s.sim.duration = 8.0 * straight_time(case) + 10.0;
    s.metrics.arrival_tolerance = TOLERANCE;
    if let Some(m) = margin {
        s.filter.margin = m;
    }
    for (key, value) in extra {
        set_parameter(&mut s, key, *value);
    }
    s
}

/// The few parameters the study varies (numbers only; `apf.field` 0 passing, 1 paper).
fn set_parameter(s: &mut Scenario, key: &str, value: f64) {
    match key {
        "apf.field" => s.apf.field = if value == 0.0 { Default::default() } else { "paper".parse().unwrap() },
        "apf.alpha" => s.apf.alpha = value,
        "apf.attraction_length" => s.apf.attraction_length = value,
        "apf.k_v" => s.apf.k_v = value,
        "apf.k_a" => s.apf.k_a = value,
        "apf.beta" => s.apf.beta = value,
        "filter.braking" => s.filter.braking = value,
        "optimiser.progress_weight" => s.optimiser.progress_weight = value,
        other => panic!("unknown parameter {other}"),
    }
}

/// Per-drone sums over a flight.
#[derive(Clone, Default)]
struct DroneDiag {
    high_risk_steps: usize,
    longest_high_risk: usize,
    run: usize,
    /// Σ of the goal-ward component of the APF command with fixed and with the drone's
    /// gains, m/s² (after the a_max clip).
    toward_fixed: f64,
    toward_own: f64,
    triggered: usize,
    replaced: usize,
    /// Σ angle between the controller's command and its APF command, rad, over the
    /// replaced steps.
    replaced_angle: f64,
    filter_active: usize,
    /// Σ |filtered − clip(nominal)|, m/s², over the active steps.
    filter_change: f64,
    /// Steps in the last LAST_WINDOW s with the filter active.
    late_active: usize,
}

fn angle(a: &Vector, b: &Vector) -> f64 {
    let d = a.norm() * b.norm();
    if d <= 0.0 {
        0.0
    } else {
        (a.dot(b) / d).clamp(-1.0, 1.0).acos()
    }
}

#[allow(clippy::too_many_lines)]
fn fly(case: &Case, spec: &str, margin: Option<f64>, extra: &[(String, f64)], frame: &SafetyModel) -> Value {
    let mut scen = scenario(case, margin, extra);
    let (name, filtered) = match spec.strip_suffix("+filter") {
        Some(name) => (name, true),
        None => (spec, false),
    };
    scen.filter.cbf = filtered;
    let ctrl = controller_by_name(name, scen.apf, &scen.optimiser).expect("a controller");
    let filtered = filtered || ctrl.always_filtered();
    let mut sim = Simulation::new(&scen, ctrl.as_ref(), frame.clone(), case.seed).expect("a valid case");
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed);
    let n = case.n;
    let apf: ApfParams = scen.apf;
    let adaptive = name.starts_with("fsa-");
    let mut out = vec![Vector::zeros(); n];
    let mut diag = vec![DroneDiag::default(); n];
    let mut first_collision: Option<Value> = None;
    let mut min_gap = f64::INFINITY;
    let steps = sim.total_steps();
    let dt = scen.sim.dt;
    let last = steps.saturating_sub((LAST_WINDOW / dt).round() as usize);
    let a_max = scen.sim.a_max;
    for step in 0..steps {
        let ctx = sim.context();
        ctrl.accelerations(&ctx, &mut rng, &mut out);
        let mut nominal_apf = vec![Vector::zeros(); n];
        for i in 0..n {
            let state = ctx.drone(i);
            let to_goal = (case.goals[i] - ctx.positions[i]).normalize();
            let fixed = apf_acceleration(&state, ctx.neighbors.of(i), ctx.obstacles, &apf, apf.fixed_gains());
            let gains = if adaptive {
                FsaApf { params: apf }.gains(ctx.scores[i], ctx.zones[i])
            } else {
                apf.fixed_gains()
            };
            let own = apf_acceleration(&state, ctx.neighbors.of(i), ctx.obstacles, &apf, gains);
            nominal_apf[i] = own;
            let d = &mut diag[i];
            d.toward_fixed += clip_norm(fixed, a_max).dot(&to_goal);
            d.toward_own += clip_norm(own, a_max).dot(&to_goal);
            if ctx.zones[i] == Zone::HighRisk {
                d.high_risk_steps += 1;
                d.run += 1;
                d.longest_high_risk = d.longest_high_risk.max(d.run);
            } else {
                d.run = 0;
            }
        }
        let zones: Vec<Zone> = ctx.zones.to_vec();
        let scores: Vec<f64> = ctx.scores.to_vec();
        for i in 0..n {
            if out[i] != nominal_apf[i] {
                diag[i].replaced += 1;
                diag[i].replaced_angle += angle(&out[i], &nominal_apf[i]);
            }
            if (name == "fsa-pio" || name == "fsa-pso") && zones[i] == Zone::HighRisk {
                diag[i].triggered += 1;
            }
        }
        sim.set_accelerations_filtered(&out, filtered).expect("finite commands");
        sim.step();
        if filtered {
            let active = sim.filter_active();
            let applied = sim.accelerations();
            for i in 0..n {
                if active[i] {
                    diag[i].filter_active += 1;
                    diag[i].filter_change += (applied[i] - clip_norm(out[i], a_max)).norm();
                    if step >= last {
                        diag[i].late_active += 1;
                    }
                }
            }
        }
        let p = sim.positions();
        for i in 0..n {
            for j in i + 1..n {
                let gap = (p[i] - p[j]).norm() - case.radii[i] - case.radii[j];
                min_gap = min_gap.min(gap);
                if gap < 0.0 && first_collision.is_none() {
                    let goal_gap = (case.goals[i] - case.goals[j]).norm();
                    first_collision = Some(json!({
                        "time": (step + 1) as f64 * dt, "pair": [i, j],
                        "radii_sum": case.radii[i] + case.radii[j], "goal_distance": goal_gap,
                        "to_goal": [(p[i] - case.goals[i]).norm(), (p[j] - case.goals[j]).norm()],
                        "zones": [zones[i].code(), zones[j].code()], "scores": [scores[i], scores[j]],
                        "replaced": [out[i] != nominal_apf[i], out[j] != nominal_apf[j]],
                    }));
                }
            }
        }
    }
    let p = sim.positions();
    let v = sim.velocities();
    let distance: Vec<f64> = (0..n).map(|i| (p[i] - case.goals[i]).norm()).collect();
    let separation =
        |i: usize, j: usize| case.radii[i] + case.radii[j] + margin.unwrap_or(scen.filter.margin);
    let stuck: Vec<Value> = (0..n)
        .filter(|&i| distance[i] > TOLERANCE)
        .map(|i| {
            let j = (0..n)
                .filter(|&j| j != i)
                .min_by(|&a, &b| (p[a] - p[i]).norm().total_cmp(&(p[b] - p[i]).norm()))
                .unwrap_or(i);
            json!({
                "drone": i, "to_goal": distance[i], "speed": v[i].norm(), "nearest": j,
                "distance": (p[i] - p[j]).norm(), "d_s": separation(i, j),
                "radii_sum": case.radii[i] + case.radii[j],
                "nearest_to_goal": distance[j], "nearest_to_my_goal": (p[j] - case.goals[i]).norm(),
                "goal_distance": (case.goals[i] - case.goals[j]).norm(),
                "late_filter_share": diag[i].late_active as f64 / (steps - last).max(1) as f64,
            })
        })
        .collect();
    let mut unreachable = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let g = (case.goals[i] - case.goals[j]).norm();
            if g < separation(i, j) {
                unreachable.push(json!([i, j, g, separation(i, j)]));
            }
        }
    }
    let metrics = sim.metrics();
    let get = |k: &str| metrics.get(k).copied().unwrap_or(f64::NAN);
    let per_drone: Vec<Value> = diag
        .iter()
        .map(|d| {
            json!({
                "high_risk": d.high_risk_steps as f64 / steps as f64,
                "longest_high_risk_s": d.longest_high_risk as f64 * dt,
                "toward_fixed": d.toward_fixed / steps as f64, "toward_own": d.toward_own / steps as f64,
                "triggered": d.triggered as f64 / steps as f64,
                "replaced": d.replaced as f64 / steps as f64,
                "replaced_angle_deg": if d.replaced > 0 { d.replaced_angle.to_degrees() / d.replaced as f64 } else { 0.0 },
                "filter_active": d.filter_active as f64 / steps as f64,
                "filter_change": if d.filter_active > 0 { d.filter_change / d.filter_active as f64 } else { 0.0 },
            })
        })
        .collect();
    json!({
        "n": n, "seed": case.seed, "controller": spec, "margin": margin.unwrap_or(scen.filter.margin),
        "collided": first_collision.is_some(), "stuck": stuck.len(),
        "failed": first_collision.is_some() || !stuck.is_empty(),
        "min_gap": min_gap, "straight_time": straight_time(case),
        "arrival_time": get("arrival_time"), "formation_error": get("formation_error"),
        "path_length": get("path_length"), "filter_active": get("filter_active"),
        "filter_infeasible": get("filter_infeasible"), "filter_inside": get("filter_inside"),
        "collisions": get("collisions"), "conflicts": get("conflicts"),
        "first_collision": first_collision, "stuck_drones": stuck, "unreachable_goals": unreachable,
        "drones": per_drone, "radii": case.radii,
    })
}

fn parse_range(s: &str) -> std::ops::Range<u64> {
    let (a, b) = s.split_once("..").expect("SEEDS as A..B");
    a.parse().expect("A")..b.parse().expect("B")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: dense_diagnosis (fly|cases) COUNTS SEEDS [CONTROLLERS [MARGIN [KEY=VALUE ...]]]";
    let mode = args.get(1).expect(usage).as_str();
    let counts: Vec<usize> =
        args.get(2).expect(usage).split(',').map(|s| s.parse().expect("a drone count")).collect();
    let seeds = parse_range(args.get(3).expect(usage));
    let cases: Vec<Case> =
        counts.iter().flat_map(|&n| seeds.clone().map(move |seed| make_case(n, seed))).collect();
    if mode == "cases" {
        for c in &cases {
            let xyz = |v: &[Vector]| v.iter().map(|p| vec![p.x, p.y, p.z]).collect::<Vec<_>>();
            let line = json!({
                "n": c.n, "seed": c.seed, "radii": c.radii, "starts": xyz(&c.starts), "goals": xyz(&c.goals),
                "duration": 8.0 * straight_time(c) + 10.0, "straight_time": straight_time(c),
            });
            println!("{line}");
        }
        return;
    }
    assert_eq!(mode, "fly", "{usage}");
    let controllers: Vec<String> = args.get(4).expect(usage).split(',').map(str::to_string).collect();
    let margin: Option<f64> = args.get(5).and_then(|s| s.parse().ok());
    let extra: Vec<(String, f64)> = args
        .iter()
        .skip(6)
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("KEY=VALUE");
            let v = if v == "paper" {
                1.0
            } else if v == "passing" {
                0.0
            } else {
                v.parse().expect("a number")
            };
            (k.to_string(), v)
        })
        .collect();
    let lines: Vec<Vec<Value>> = cases
        .par_iter()
        .map(|c| {
            let frame =
                calibrate(&scenario(c, margin, &extra), &RunOptions::default()).expect("a calibrated frame");
            controllers.iter().map(|spec| fly(c, spec, margin, &extra, &frame)).collect()
        })
        .collect();
    for line in lines.into_iter().flatten() {
        println!("{line}");
    }
}
