//! The decoupling test of DESectBot (seed 001, Section IV-B, Table II), read off a waypoint
//! trajectory: one segment bent in steps while the others are held straight, and at the end of
//! every hold the bend of the segments that were not actuated is measured.
//!
//! The plan is derived from the waypoints rather than written twice: a *hold* is two
//! consecutive waypoints with the same ψ, and its measurement instant is the second one's time
//! (the robot has had the whole hold to settle, as the seed's camera waited at each 10° step).
//! A hold is a step of the test when exactly one segment is commanded bent and every other is
//! commanded straight; holds with everything straight (between the two cases) are not steps.

use crate::math::THETA_0;
use crate::sample::Psi;

/// A commanded bend below this is "straight", rad (0.01°: a waypoint written in whole
/// degrees is either 0 or at least 1°).
const STRAIGHT_RAD: f64 = 1.745e-4;

/// One measured step: at `at_s`, `segment` (1-based) is commanded to bend by
/// `commanded_bend_rad` (the seed's θ = π/2 − θ_L) and every other segment straight.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DecouplingStep {
    pub at_s: f64,
    pub segment: usize,
    pub commanded_bend_rad: f64,
}

/// The steps of a decoupling test in time order; empty when the waypoints hold no step (a
/// scene that asks for the test is then refused).
///
/// # Examples
/// ```
/// use axode::sample::Psi;
/// use axode::scenario::decoupling_steps;
/// let straight = Psi::from_deg_pairs(&[90.0, 0.0, 90.0, 0.0]);
/// let seg1_at_10 = Psi::from_deg_pairs(&[80.0, 0.0, 90.0, 0.0]);
/// let points = vec![
///     (0.0, straight.clone()),
///     (1.0, seg1_at_10.clone()),
///     (2.0, seg1_at_10),
///     (3.0, straight),
/// ];
/// let steps = decoupling_steps(&points);
/// assert_eq!(steps.len(), 1);
/// assert_eq!((steps[0].at_s, steps[0].segment), (2.0, 1));
/// assert!((steps[0].commanded_bend_rad - 10f64.to_radians()).abs() < 1e-12);
/// ```
pub fn decoupling_steps(points: &[(f64, Vec<Psi>)]) -> Vec<DecouplingStep> {
    points
        .windows(2)
        .filter(|w| w[0].1 == w[1].1)
        .filter_map(|w| {
            let (at_s, psi) = (w[1].0, &w[1].1);
            let bent: Vec<(usize, f64)> = psi
                .iter()
                .enumerate()
                .map(|(i, p)| (i + 1, THETA_0 - p.theta_l))
                .filter(|(_, bend)| bend.abs() > STRAIGHT_RAD)
                .collect();
            match bent.as_slice() {
                [(segment, bend)] => Some(DecouplingStep {
                    at_s,
                    segment: *segment,
                    commanded_bend_rad: *bend,
                }),
                _ => None,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn psi(deg: &[f64]) -> Vec<Psi> {
        Psi::from_deg_pairs(deg)
    }

    #[test]
    fn moves_holds_with_two_bent_segments_and_straight_holds_are_not_steps() {
        let points = vec![
            (0.0, psi(&[90.0, 0.0, 90.0, 0.0])),
            (1.0, psi(&[90.0, 0.0, 90.0, 0.0])), // straight hold: not a step
            (2.0, psi(&[70.0, 0.0, 90.0, 0.0])), // a move: not a hold
            (3.0, psi(&[70.0, 0.0, 80.0, 0.0])),
            (4.0, psi(&[70.0, 0.0, 80.0, 0.0])), // two bent: not a step
            (5.0, psi(&[90.0, 0.0, 60.0, 30.0])),
            (6.0, psi(&[90.0, 0.0, 60.0, 30.0])), // segment 2 at 30°
        ];
        let steps = decoupling_steps(&points);
        assert_eq!(steps.len(), 1);
        assert_eq!(steps[0].segment, 2);
        assert_eq!(steps[0].at_s, 6.0);
        assert!((steps[0].commanded_bend_rad - 30f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_bend_beyond_straight_either_way_counts_and_its_sign_is_kept() {
        // θ_L > π/2 is a bend the other way in the paper's convention.
        let points = vec![
            (0.0, psi(&[100.0, 0.0, 90.0, 0.0])),
            (1.0, psi(&[100.0, 0.0, 90.0, 0.0])),
        ];
        let steps = decoupling_steps(&points);
        assert_eq!(steps.len(), 1);
        assert!((steps[0].commanded_bend_rad + 10f64.to_radians()).abs() < 1e-12);
    }
}
