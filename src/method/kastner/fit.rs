//! Which segment's point force explains a residual best (`attribution = fit`, `hybrid` and
//! `change`).

use nalgebra::DVector;

use crate::kinematics::point_force_fit_weighted;
use crate::robot::Robot;
use crate::sample::Psi;

/// How much more than the best hypothesis leaves unexplained a more proximal one may leave and
/// still be blamed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum FitRule {
    /// At most this many times as much (unweighted residuals: `fit`, `hybrid`).
    Ratio(f64),
    /// At most this much more, in units of the weights' noise squared (a likelihood ratio:
    /// `change`).
    Margin(f64),
}

/// The segment (1-based) to blame, among those `open` allows: each segment's best disk is the
/// one whose point force leaves the least of the residual `q_c` unexplained
/// (`kinematics::point_force_fit_weighted`, each entry weighed by `weights`), and the most
/// proximal segment whose best `rule` admits beside the least of all is blamed; with that least.
/// `None` if none is open.
pub(super) fn best_fit_segment(
    robot: &Robot,
    psi: &[Psi],
    q_c: &DVector<f64>,
    rule: FitRule,
    weights: Option<&DVector<f64>>,
    open: impl Fn(usize) -> bool,
) -> Option<(usize, f64)> {
    let per_segment: Vec<(usize, f64)> = (1..=robot.n_segments())
        .filter(|&k| open(k))
        .map(|k| {
            let left = (1..=robot.segments[k - 1].disks)
                .map(|j| point_force_fit_weighted(robot, psi, q_c, k, j, weights).1)
                .fold(f64::INFINITY, f64::min);
            (k, left)
        })
        .collect();
    let least = per_segment
        .iter()
        .map(|(_, l)| *l)
        .fold(f64::INFINITY, f64::min);
    let admits = |left: f64| match rule {
        FitRule::Ratio(ratio) => left <= ratio * least,
        FitRule::Margin(margin) => left <= least + margin,
    };
    per_segment
        .iter()
        .find(|(_, l)| admits(*l))
        .map(|(k, _)| (*k, least))
}

/// The shipped bajo2012 robot and a pose with every segment bent in its own plane, for tests.
#[cfg(test)]
pub(super) fn bent_bajo2012() -> (Robot, Vec<Psi>) {
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).expect("shipped robot");
    let psi = [(1.1, 0.4), (0.9, -1.2), (1.3, 2.0)]
        .iter()
        .map(|&(theta_l, delta)| Psi { theta_l, delta })
        .collect();
    (robot, psi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::disk_position_jacobian;

    #[test]
    fn the_margin_blames_a_distal_segment_only_beyond_what_chance_explains() {
        // A force at segment 2's disk 1, next to segment 1's end disk, loads segment 1's two
        // entries and a little of segment 2's. Scaled so that what it puts beyond segment 1 is
        // 6 in units of the noise squared, segment 1's hypothesis (three unknowns for its two
        // entries) leaves exactly that 6 and segment 2's nothing: the ratio rule blames segment
        // 2 on a misfit that noise makes as often as not, the margin of 9 (a likelihood ratio
        // at 3σ of one degree of freedom) keeps segment 1. The same force with 100 beyond
        // segment 1, or a force at segment 2's disk 6, is blamed on segment 2 by either rule.
        let (robot, psi) = bent_bajo2012();
        let sigma = 1e-5;
        let weights = DVector::from_element(6, 1.0 / sigma);
        let force = |segment, disk| {
            disk_position_jacobian(&robot, &psi, segment, disk).transpose()
                * DVector::from_vec(vec![0.3, -0.2, 0.1])
        };
        let beyond_segment_1 = |q: &DVector<f64>| (q.rows(2, 4) / sigma).norm_squared();
        let g = force(2, 1);
        let scaled = |beyond: f64| &g * (beyond / beyond_segment_1(&g)).sqrt();
        let left = |q: &DVector<f64>, k: usize| {
            (1..=robot.segments[k - 1].disks)
                .map(|j| point_force_fit_weighted(&robot, &psi, q, k, j, Some(&weights)).1)
                .fold(f64::INFINITY, f64::min)
        };
        let q1 = scaled(6.0);
        assert!((left(&q1, 1) - 6.0).abs() < 1e-6, "{}", left(&q1, 1));
        assert!(left(&q1, 2) < 1e-6, "{}", left(&q1, 2));
        let all = |_| true;
        let blame = |q: &DVector<f64>, rule, open: &dyn Fn(usize) -> bool| {
            best_fit_segment(&robot, &psi, q, rule, Some(&weights), open).map(|(k, _)| k)
        };
        assert_eq!(blame(&q1, FitRule::Margin(9.0), &all), Some(1));
        assert_eq!(blame(&q1, FitRule::Ratio(1.0), &all), Some(2));
        for q in [scaled(100.0), force(2, 6)] {
            for rule in [FitRule::Margin(9.0), FitRule::Ratio(1.0)] {
                assert_eq!(blame(&q, rule, &all), Some(2), "{rule:?}");
            }
        }
        // Only open segments are blamed.
        assert_eq!(blame(&q1, FitRule::Margin(9.0), &|k| k != 1), Some(2));
    }
}
