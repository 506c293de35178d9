//! The pre-roll command: from straight to a target ψ by a linear ramp, before a scene's clock
//! (or `axode shape`'s hold) starts. One ramp for every caller, so a scene's settled start and
//! `axode shape`'s settled shape come from the same command history.

use crate::math::THETA_0;
use crate::sample::Psi;

/// The command at `t_s` of a linear ramp from straight (θ_L = θ0, δ = 0) to `psi_target` over
/// `ramp_s`, then held: both θ_L and δ move by the fraction f = min(t/ramp, 1) of the way
/// (f = 1 throughout for `ramp_s` ≤ 0). Ramping δ with θ_L turns the bending plane while the
/// segment is still nearly straight, where turning it costs almost nothing.
///
/// # Examples
/// ```
/// use axode::kinematics::preroll_psi;
/// use axode::math::THETA_0;
/// use axode::sample::Psi;
/// let target = [Psi { theta_l: THETA_0 - 0.4, delta: 1.0 }];
/// let half = preroll_psi(&target, 0.5, 1.0);
/// assert!((half[0].theta_l - (THETA_0 - 0.2)).abs() < 1e-15);
/// assert!((half[0].delta - 0.5).abs() < 1e-15);
/// assert_eq!(preroll_psi(&target, 0.0, 1.0)[0], Psi { theta_l: THETA_0, delta: 0.0 });
/// assert_eq!(preroll_psi(&target, 2.0, 1.0), preroll_psi(&target, 0.0, 0.0));
/// ```
pub fn preroll_psi(psi_target: &[Psi], t_s: f64, ramp_s: f64) -> Vec<Psi> {
    let f = if ramp_s > 0.0 {
        (t_s / ramp_s).min(1.0)
    } else {
        1.0
    };
    psi_target
        .iter()
        .map(|p| Psi {
            theta_l: THETA_0 + f * (p.theta_l - THETA_0),
            delta: f * p.delta,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_ends_on_the_target_and_stays_there() {
        let target = [
            Psi {
                theta_l: 45f64.to_radians(),
                delta: -0.3,
            },
            Psi {
                theta_l: 100f64.to_radians(),
                delta: 2.0,
            },
        ];
        for t in [1.0, 1.5, 10.0] {
            let held = preroll_psi(&target, t, 1.0);
            for (h, p) in held.iter().zip(&target) {
                assert!((h.theta_l - p.theta_l).abs() < 1e-15 && h.delta == p.delta);
            }
        }
    }

    #[test]
    fn the_ramp_is_linear_in_time() {
        let target = [Psi {
            theta_l: 30f64.to_radians(),
            delta: 0.9,
        }];
        let at = |t: f64| preroll_psi(&target, t, 0.8)[0];
        // Equal steps in time give equal steps in θ_L and δ.
        let (a, b, c) = (at(0.1), at(0.3), at(0.5));
        assert!(((b.theta_l - a.theta_l) - (c.theta_l - b.theta_l)).abs() < 1e-15);
        assert!(((b.delta - a.delta) - (c.delta - b.delta)).abs() < 1e-15);
        assert!((at(0.4).delta - 0.45).abs() < 1e-15);
    }
}
