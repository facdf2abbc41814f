//! Goals the safety filter cannot let every drone reach: two drones whose final targets
//! (goals or formation slots) lie closer together than the separation the filter keeps,
//! D_s = rᵢ + rⱼ + `filter.margin` (docs/method.md §4b), cannot both be at their targets
//! while the filter is on. One of them parks short, by up to D_s − |x_g,i − x_g,j|; a run
//! reports the pairs at its start (`filter_unreachable_goals`) and the Python side warns.

use crate::math::Vector;

/// A pair of final targets closer than the filter's separation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TooClose {
    /// The two drones, i < j.
    pub pair: (usize, usize),
    /// |x_g,i − x_g,j|, m.
    pub distance: f64,
    /// D_s = rᵢ + rⱼ + margin, m.
    pub separation: f64,
}

/// Every pair of `targets` (final targets, m) closer than rᵢ + rⱼ + `margin`, with
/// `radii` (m, one per drone), in (i, j) order. O(N²) pairs, with a sort-and-sweep on x
/// so that a large swarm of well-spaced targets costs O(N log N + pairs within reach).
pub fn unreachable_goals(targets: &[Vector], radii: &[f64], margin: f64) -> Vec<TooClose> {
    assert_eq!(targets.len(), radii.len(), "one radius per target");
    let reach = 2.0 * radii.iter().copied().fold(0.0, f64::max) + margin;
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by(|&a, &b| targets[a].x.total_cmp(&targets[b].x));
    let mut out = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if targets[j].x - targets[i].x >= reach {
                break;
            }
            let separation = radii[i] + radii[j] + margin;
            let distance = (targets[i] - targets[j]).norm();
            if distance < separation {
                out.push(TooClose { pair: (i.min(j), i.max(j)), distance, separation });
            }
        }
    }
    out.sort_by_key(|c| c.pair);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_brute_force_pairs() {
        let mut state = 7u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for margin in [0.0, 1.0, 13.0] {
            let targets: Vec<Vector> =
                (0..60).map(|_| Vector::new(200.0 * next(), 200.0 * next(), 10.0 * next())).collect();
            let radii: Vec<f64> = (0..60).map(|_| 1.0 + 7.0 * next()).collect();
            let got = unreachable_goals(&targets, &radii, margin);
            let mut want = Vec::new();
            for i in 0..60 {
                for j in i + 1..60 {
                    let d = (targets[i] - targets[j]).norm();
                    if d < radii[i] + radii[j] + margin {
                        want.push((i, j));
                    }
                }
            }
            assert_eq!(got.iter().map(|c| c.pair).collect::<Vec<_>>(), want, "margin {margin}");
            assert!(!want.is_empty() || margin == 0.0);
            for c in &got {
                assert!(c.distance < c.separation);
            }
        }
    }
}
