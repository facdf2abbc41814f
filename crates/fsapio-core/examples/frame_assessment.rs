//! Prints the test of docs/method.md §2a for a scenario's frame on Monte-Carlo plain-APF runs:
//! `cargo run --release -p fsapio-core --example frame_assessment -- paper 20`.
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::frame::assess::assess_frame;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;

fn build(name: &str, seed: u64, nominal: bool) -> Scenario {
    let p = if nominal { 0.0 } else { 1.0 };
    match name {
        "paper" => Scenario::paper(seed, p),
        "antipodal" => {
            Scenario::antipodal(std::env::var("N").map_or(10, |v| v.parse().unwrap()), 200.0, seed, p)
        }
        "crossing" => Scenario::crossing(std::env::var("N").map_or(5, |v| v.parse().unwrap()), seed, p),
        "forest" => Scenario::forest(10, 40, seed),
        "corridor" => Scenario::corridor(5, 200.0, seed, p),
        _ => panic!("unknown scenario {name}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("paper", |s| s.as_str());
    let runs: u64 = args.get(2).map_or(20, |s| s.parse().unwrap());
    let fit_seed = if name == "forest" { 1000 } else { 0 };
    let mut nominal = build(name, fit_seed, name != "forest");
    if let Ok(c) = std::env::var("CAL") {
        nominal.set_choice("safety.calibration", &c).unwrap();
    }
    let frame = calibrate(&nominal, &RunOptions::default()).unwrap();
    eprintln!("{} {:?}", frame.calibration_name(), frame.score_map);
    let test: Vec<Scenario> = (1..=runs).map(|k| build(name, k, false)).collect();
    if std::env::var("COLS").is_ok() {
        column_aucs(&test);
    }
    let a = assess_frame(&test, &frame, &RunOptions::default()).unwrap();
    println!(
        "{name}: AUC {:.3} recall {:.3} precision {:.3} share {:.4} danger-safe {:.3} (danger {} of {})",
        a.auc,
        a.recall(),
        a.precision(),
        a.share(),
        a.danger_safe(),
        a.danger_steps,
        a.drone_steps
    );
}

#[allow(dead_code)]
fn column_aucs(test: &[Scenario]) {
    let mut rows = Vec::new();
    let mut labels = Vec::new();
    let mut m = 0;
    for s in test {
        let f = fsapio_core::simulation::frame::flight::fly_apf(s, 1, None, true, &RunOptions::default())
            .unwrap();
        m = f.n_features;
        rows.extend(f.rows);
        labels.extend(f.labels);
    }
    for j in 0..m {
        let col: Vec<f64> = rows.chunks_exact(m).map(|r| r[j]).collect();
        eprintln!("column {j}: AUC {:.3}", fsapio_core::simulation::frame::assess::roc_auc(&col, &labels));
    }
}
