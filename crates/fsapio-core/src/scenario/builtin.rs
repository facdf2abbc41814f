//! The built-in scenarios (geometry in metres, z up; the formation's altitude is 60 m
//! and cylinders are 200 m tall, so nothing flies over them):
//!
//! * [`Scenario::paper`] — the paper's five-UAV case (docs/method.md §6; Table 2 values). The
//!   paper gives parameters, not geometry; fsapio's, fixed before any optimiser-based
//!   controller was run on it: a V formation of 5 (slots 30 m apart) flies 1 800 m
//!   east at 10 m/s through (a) a gate of two cylinders (r = 30 m) whose 300 m gap is
//!   narrower than the 2·d0 of obstacle repulsion, so the field squeezes the wings
//!   together; (b) a cylinder on the route at x = 1 000 m that splits the formation;
//!   (c) a second gate at x = 1 400 m with a 240 m gap; and (d) oncoming traffic: 3
//!   drones in trail flying west along y = 15 m from x = 2 800 m to 1 150 m, which
//!   meet the formation head-on inside gate (c) at about t = 140 s — spatial
//!   congestion, local conflicts and path intersections, the situations the paper
//!   names. 8 drones in all. Monte-Carlo: the seed shifts every cylinder by up to
//!   ±20 m in x and y, every start by up to ±5 m, and the oncoming group's start by
//!   up to ±50 m along its route.
//!
//!   Why this geometry: cross traffic flying perpendicular to the route gives plain
//!   APF zero conflicts — its 40 m inter-drone repulsion keeps perpendicular traffic
//!   20 m or more apart — so it would test nothing. The head-on meeting in a gap was
//!   chosen with only `apf` and `fsa-apf` run on it, so it favours no optimiser, and
//!   is kept fixed so results stay comparable.
//! * [`Scenario::antipodal`] — N drones on a horizontal circle fly to the opposite
//!   point (the classic ORCA benchmark); starts jittered by up to ±0.5 m × `noise`.
//! * [`Scenario::crossing`] — two V formations of n meet head-on (lateral offset 10 m).
//! * [`Scenario::forest`] — N drones abreast cross a random field of cylinders.
//! * [`Scenario::corridor`] — a V formation through a corridor between two rows of
//!   cylinders (`gap` m wide), where APF's narrow-passage oscillation shows.

use crate::error::{require_non_negative, require_positive, FsapioError, Result};
use crate::limits;
use crate::math::Vector;
use crate::scenario::Scenario;
use crate::world::guidance::Group;
use crate::world::obstacles::Cylinder;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

impl Scenario {
    /// The paper's scenario (see the module docs); `perturbation` scales the
    /// Monte-Carlo perturbations drawn from `seed` (0 gives the nominal geometry). The
    /// arguments are used as given: [`Scenario::try_paper`] refuses nonsense.
    pub fn paper(seed: u64, perturbation: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut jitter = |amplitude: f64| perturbation * amplitude * rng.random_range(-1.0..=1.0);
        let altitude = 60.0;
        let v_slots = [(0.0, 0.0), (-30.0, 30.0), (-30.0, -30.0), (-60.0, 60.0), (-60.0, -60.0)];
        let cylinders = [(500.0, 180.0), (500.0, -180.0), (1000.0, 0.0), (1400.0, 150.0), (1400.0, -150.0)];
        let obstacles = cylinders
            .iter()
            .map(|&(x, y)| Cylinder {
                center_x: x + jitter(20.0),
                center_y: y + jitter(20.0),
                radius: 30.0,
                height: 200.0,
            })
            .collect();
        let formation = Group {
            start: Vector::new(0.0, 0.0, altitude),
            goal: Vector::new(1800.0, 0.0, altitude),
            cruise_speed: 10.0,
            members: (0..5).collect(),
            slots: v_slots.iter().map(|&(x, y)| Vector::new(x, y, 0.0)).collect(),
        };
        let cross_start = 2800.0 + jitter(50.0);
        let cross = Group {
            start: Vector::new(cross_start, 15.0, altitude),
            goal: Vector::new(1150.0, 15.0, altitude),
            cruise_speed: 10.0,
            members: (5..8).collect(),
            slots: (0..3).map(|k| Vector::new(-30.0 * k as f64, 0.0, 0.0)).collect(),
        };
        let mut positions = Vec::new();
        let mut velocities = Vec::new();
        for group in [&formation, &cross] {
            let rotation = group.rotation();
            let heading = (group.goal - group.start).normalize();
            for slot in &group.slots {
                let p = group.start + rotation * slot;
                positions.push(Vector::new(p.x + jitter(5.0), p.y + jitter(5.0), p.z));
                velocities.push(heading * group.cruise_speed);
            }
        }
        Self::new("paper", positions, velocities, vec![formation, cross], obstacles)
    }

    /// N drones on a circle of `radius` m swap to the opposite points (own goals, 10 m/s).
    /// The arguments are used as given: [`Scenario::try_antipodal`] refuses nonsense.
    pub fn antipodal(n: usize, radius: f64, seed: u64, noise: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let mut positions = Vec::with_capacity(n);
        let mut groups = Vec::with_capacity(n);
        for i in 0..n {
            let angle = std::f64::consts::TAU * i as f64 / n as f64;
            let mut jitter = || noise * 0.5 * rng.random_range(-1.0..=1.0);
            let start =
                Vector::new(radius * angle.cos() + jitter(), radius * angle.sin() + jitter(), altitude);
            let goal = Vector::new(-radius * angle.cos(), -radius * angle.sin(), altitude);
            positions.push(start);
            groups.push(Group {
                start,
                goal,
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            });
        }
        let mut scenario = Self::new("antipodal", positions, vec![Vector::zeros(); n], groups, Vec::new());
        scenario.sim.duration = 2.0 * radius / 10.0 + 60.0;
        scenario
    }

    /// Two V formations of `n` drones each meet head-on along x (10 m lateral offset).
    /// The arguments are used as given: [`Scenario::try_crossing`] refuses nonsense.
    pub fn crossing(n: usize, seed: u64, perturbation: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let v_slot = |k: usize| {
            let rank = k.div_ceil(2) as f64;
            let side = if k % 2 == 1 { 1.0 } else { -1.0 };
            Vector::new(-30.0 * rank, side * 30.0 * rank, 0.0)
        };
        let mut positions = Vec::new();
        let mut velocities = Vec::new();
        let mut groups = Vec::new();
        for (g, (start, goal)) in
            [((-1000.0, 0.0), (1000.0, 0.0)), ((1000.0, 10.0), (-1000.0, 10.0))].into_iter().enumerate()
        {
            let group = Group {
                start: Vector::new(start.0, start.1, altitude),
                goal: Vector::new(goal.0, goal.1, altitude),
                cruise_speed: 10.0,
                members: (g * n..(g + 1) * n).collect(),
                slots: (0..n).map(v_slot).collect(),
            };
            let rotation = group.rotation();
            let heading = (group.goal - group.start).normalize();
            for slot in &group.slots {
                let p = group.start + rotation * slot;
                let mut jitter = || perturbation * 5.0 * rng.random_range(-1.0..=1.0);
                positions.push(Vector::new(p.x + jitter(), p.y + jitter(), p.z));
                velocities.push(heading * group.cruise_speed);
            }
            groups.push(group);
        }
        let mut scenario = Self::new("crossing", positions, velocities, groups, Vec::new());
        scenario.sim.duration = 240.0;
        scenario
    }

    /// The benchmarks' dense random crossing: `n` drones uniform in a square at 25 m
    /// spacing (one per 625 m², side 25√n m) at 60 m altitude, at rest, each bound for
    /// its mirror image through the centre at 10 m/s, R = 60 m (≈ 18 drones within R)
    /// and the 10 nearest kept (ORCA's maxNeighbors). `benchmarks/bench_swarm.py` builds
    /// the same geometry from NumPy's generator. A drone drawn closer than two body
    /// radii to an earlier one (about one in a hundred) is drawn again, from a second
    /// stream of the seed, so that no two bodies overlap at the start and the other
    /// drones keep the first stream's draws.
    pub fn dense_crossing(n: usize, seed: u64) -> Self {
        let side = 25.0 * (n as f64).sqrt();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut redraw = ChaCha8Rng::seed_from_u64(seed);
        redraw.set_stream(1);
        let contact = 2.0 * crate::world::separation::Separation::default().body_radius;
        let mut grid: std::collections::HashMap<(i64, i64), Vec<Vector>> = std::collections::HashMap::new();
        let cell = |p: &Vector| ((p.x / contact).floor() as i64, (p.y / contact).floor() as i64);
        let mut positions: Vec<Vector> = Vec::with_capacity(n);
        for _ in 0..n {
            let mut p = Vector::new(rng.random_range(0.0..side), rng.random_range(0.0..side), 60.0);
            let overlaps = |p: &Vector, grid: &std::collections::HashMap<(i64, i64), Vec<Vector>>| {
                let (x, y) = cell(p);
                (-1..=1).any(|dx| {
                    (-1..=1).any(|dy| {
                        grid.get(&(x + dx, y + dy))
                            .is_some_and(|cell| cell.iter().any(|q| (p - q).norm() < contact))
                    })
                })
            };
            while overlaps(&p, &grid) {
                p = Vector::new(redraw.random_range(0.0..side), redraw.random_range(0.0..side), 60.0);
            }
            grid.entry(cell(&p)).or_default().push(p);
            positions.push(p);
        }
        let centre = Vector::new(side / 2.0, side / 2.0, 60.0);
        let groups = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| Group {
                start: p,
                goal: 2.0 * centre - p,
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            })
            .collect();
        let mut scenario =
            Self::new("dense-crossing", positions, vec![Vector::zeros(); n], groups, Vec::new());
        scenario.safety.indicators.perception_radius = 60.0;
        scenario.safety.indicators.max_neighbors = Some(10);
        scenario
    }

    /// `n` drones abreast (40 m apart) fly 2 000 m east through `n_obstacles` random
    /// cylinders (r ∈ [10, 30] m, at least 60 m apart surface to surface) in
    /// x ∈ [300, 1700] m, |y| ≤ 20 n + 200 m. The arguments are used as given:
    /// [`Scenario::try_forest`] refuses nonsense.
    pub fn forest(n: usize, n_obstacles: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let half_width = 20.0 * n as f64 + 200.0;
        let mut obstacles: Vec<Cylinder> = Vec::new();
        let mut attempts = 0;
        while obstacles.len() < n_obstacles && attempts < 100 * n_obstacles.max(1) {
            attempts += 1;
            let c = Cylinder {
                center_x: rng.random_range(300.0..1700.0),
                center_y: rng.random_range(-half_width..half_width),
                radius: rng.random_range(10.0..30.0),
                height: 200.0,
            };
            let apart = obstacles.iter().all(|o| {
                ((o.center_x - c.center_x).powi(2) + (o.center_y - c.center_y).powi(2)).sqrt()
                    - o.radius
                    - c.radius
                    >= 60.0
            });
            if apart {
                obstacles.push(c);
            }
        }
        let mut positions = Vec::new();
        let mut groups = Vec::new();
        for i in 0..n {
            let y = 40.0 * (i as f64 - (n as f64 - 1.0) / 2.0);
            let start = Vector::new(0.0, y, altitude);
            positions.push(start);
            groups.push(Group {
                start,
                goal: Vector::new(2000.0, y, altitude),
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            });
        }
        let velocities = vec![Vector::new(10.0, 0.0, 0.0); n];
        let mut scenario = Self::new("forest", positions, velocities, groups, obstacles);
        // The carrots reach the goals at 200 s; 60 s more to arrive behind them.
        scenario.sim.duration = 260.0;
        scenario
    }

    /// A V formation of `n` drones flies through a corridor `gap` m wide between two
    /// rows of cylinders (r = 20 m, 60 m apart) from x = 500 to 1 300 m. The arguments
    /// are used as given: [`Scenario::try_corridor`] refuses nonsense.
    pub fn corridor(n: usize, gap: f64, seed: u64, perturbation: f64) -> Self {
        let mut scenario = Self::crossing(n, seed, perturbation);
        scenario.positions.truncate(n);
        scenario.velocities.truncate(n);
        scenario.groups.truncate(1);
        let group = &mut scenario.groups[0];
        let shift = Vector::new(1000.0, 0.0, 0.0);
        group.start += shift;
        group.goal = Vector::new(1800.0, 0.0, group.goal.z);
        for p in &mut scenario.positions {
            *p += shift;
        }
        let radius = 20.0;
        scenario.obstacles = (0..=13)
            .flat_map(|k| {
                let x = 500.0 + 60.0 * k as f64;
                [1.0, -1.0].map(|side| Cylinder {
                    center_x: x,
                    center_y: side * (gap / 2.0 + radius),
                    radius,
                    height: 200.0,
                })
            })
            .collect();
        scenario.name = "corridor".into();
        scenario.sim.duration = 200.0;
        scenario
    }
}

/// `n` at least 1: a built-in scenario of no drones has nothing to fly.
fn require_drones(n: usize) -> Result<()> {
    if n == 0 {
        return Err(FsapioError::OutOfRange { name: "n", value: 0.0, requirement: "at least 1" });
    }
    limits::require_count("n", n, limits::MAX_DRONES, "drones")
}

/// The fallible builders, for arguments from outside (the Python binding, files, a
/// user's input): each refuses, naming the argument, what would build a scenario other
/// than the one described (a negative radius mirrors the circle, a negative gap crosses
/// the cylinder rows), not a scenario at all (NaN, ±inf, no drones), or more than
/// [`crate::limits::MAX_DRONES`] drones / [`crate::limits::MAX_OBSTACLES`] obstacles
/// (refused before anything is allocated); then builds and validates. The infallible
/// builders above take their arguments as given.
impl Scenario {
    /// [`Scenario::paper`]; `perturbation` finite and ≥ 0.
    pub fn try_paper(seed: u64, perturbation: f64) -> Result<Self> {
        require_non_negative("perturbation", perturbation)?;
        validated(Self::paper(seed, perturbation))
    }

    /// [`Scenario::antipodal`]; `n` in 1..=`MAX_DRONES`, `radius` (m) finite and > 0,
    /// `noise` finite and ≥ 0.
    pub fn try_antipodal(n: usize, radius: f64, seed: u64, noise: f64) -> Result<Self> {
        require_drones(n)?;
        require_positive("radius", radius)?;
        require_non_negative("noise", noise)?;
        validated(Self::antipodal(n, radius, seed, noise))
    }

    /// [`Scenario::crossing`]; `n` in 1..=`MAX_DRONES`, `perturbation` finite and ≥ 0.
    pub fn try_crossing(n: usize, seed: u64, perturbation: f64) -> Result<Self> {
        require_drones(n)?;
        require_non_negative("perturbation", perturbation)?;
        validated(Self::crossing(n, seed, perturbation))
    }

    /// [`Scenario::forest`]; `n` in 1..=`MAX_DRONES`, `n_obstacles` ≤ `MAX_OBSTACLES`.
    pub fn try_forest(n: usize, n_obstacles: usize, seed: u64) -> Result<Self> {
        require_drones(n)?;
        limits::require_count("n_obstacles", n_obstacles, limits::MAX_OBSTACLES, "obstacles")?;
        validated(Self::forest(n, n_obstacles, seed))
    }

    /// [`Scenario::corridor`]; `n` in 1..=`MAX_DRONES`, `gap` (m) finite and > 0,
    /// `perturbation` finite and ≥ 0.
    pub fn try_corridor(n: usize, gap: f64, seed: u64, perturbation: f64) -> Result<Self> {
        require_drones(n)?;
        require_positive("gap", gap)?;
        require_non_negative("perturbation", perturbation)?;
        validated(Self::corridor(n, gap, seed, perturbation))
    }
}

fn validated(scenario: Scenario) -> Result<Scenario> {
    scenario.validate()?;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dense_crossing_never_starts_two_bodies_overlapping() {
        for seed in 0..3 {
            let s = Scenario::dense_crossing(3000, seed);
            let p = &s.positions;
            let closest = (0..p.len())
                .flat_map(|j| (0..j).map(move |i| (p[i] - p[j]).norm()))
                .fold(f64::INFINITY, f64::min);
            assert!(closest >= 2.0, "seed {seed}: {closest}");
            assert!(s.validate().is_ok());
        }
    }

    #[test]
    fn nonsense_arguments_are_refused_by_name() {
        let message = |r: Result<Scenario>| r.unwrap_err().to_string();
        assert_eq!(
            message(Scenario::try_antipodal(10, -200.0, 0, 0.0)),
            "radius must be finite and > 0; got -200"
        );
        assert_eq!(message(Scenario::try_antipodal(10, 0.0, 0, 0.0)), "radius must be finite and > 0; got 0");
        assert_eq!(
            message(Scenario::try_antipodal(10, f64::NAN, 0, 0.0)),
            "radius must be finite and > 0; got NaN"
        );
        assert_eq!(message(Scenario::try_antipodal(0, 200.0, 0, 0.0)), "n must be at least 1; got 0");
        assert_eq!(
            message(Scenario::try_antipodal(3, 200.0, 0, -1.0)),
            "noise must be finite and >= 0; got -1"
        );
        assert_eq!(
            message(Scenario::try_corridor(5, -500.0, 0, 1.0)),
            "gap must be finite and > 0; got -500"
        );
        assert_eq!(
            message(Scenario::try_corridor(5, f64::INFINITY, 0, 1.0)),
            "gap must be finite and > 0; got inf"
        );
        assert_eq!(
            message(Scenario::try_crossing(5, 0, f64::NAN)),
            "perturbation must be finite and >= 0; got NaN"
        );
        assert_eq!(message(Scenario::try_forest(0, 40, 0)), "n must be at least 1; got 0");
        assert_eq!(message(Scenario::try_paper(0, -1.0)), "perturbation must be finite and >= 0; got -1");
    }

    #[test]
    fn too_many_drones_or_obstacles_are_refused_before_building() {
        let message = |r: Result<Scenario>| r.unwrap_err().to_string();
        assert!(message(Scenario::try_antipodal(usize::MAX, 200.0, 0, 0.0)).starts_with("n "));
        assert!(message(Scenario::try_forest(10, usize::MAX, 0)).starts_with("n_obstacles "));
    }

    #[test]
    fn the_default_arguments_build_what_the_infallible_builders_build() {
        assert_eq!(Scenario::try_paper(3, 1.0).unwrap(), Scenario::paper(3, 1.0));
        assert_eq!(
            Scenario::try_antipodal(10, 200.0, 1, 0.5).unwrap(),
            Scenario::antipodal(10, 200.0, 1, 0.5)
        );
        assert_eq!(Scenario::try_crossing(5, 2, 1.0).unwrap(), Scenario::crossing(5, 2, 1.0));
        assert_eq!(Scenario::try_forest(10, 40, 4).unwrap(), Scenario::forest(10, 40, 4));
        assert_eq!(Scenario::try_corridor(5, 200.0, 5, 1.0).unwrap(), Scenario::corridor(5, 200.0, 5, 1.0));
    }
}
