//! The paper's plain numerical differentiation of (23)–(24) between consecutive samples.

use super::{RelativePose, SensedTwist, TwistEstimator};
use crate::math::{so3_exp, so3_log};
use crate::screw::Twist;

/// Backward difference of consecutive relative poses. The quotient is a second-order estimate of
/// the derivative at the midpoint of the two samples, so that is the instant it is attributed
/// to (with the mean position and the half-way rotation): a delay of half a sample period.
#[derive(Debug, Clone, Default)]
pub struct BackwardDifference {
    previous: Option<RelativePose>,
}

/// The instant a difference of the samples at `prev_t_s` and `t_s` is attributed to.
pub(super) fn instant_between(prev_t_s: f64, t_s: f64) -> f64 {
    0.5 * (prev_t_s + t_s)
}

impl TwistEstimator for BackwardDifference {
    fn push(&mut self, pose: &RelativePose) -> Option<SensedTwist> {
        let prev = self.previous.replace(*pose)?;
        let dt = pose.t_s - prev.t_s;
        // Negated on purpose: a NaN interval is rejected too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(dt > 0.0) {
            return None;
        }
        let step = so3_log(&(pose.r_g_in_b * prev.r_g_in_b.transpose()));
        Some(SensedTwist {
            t_s: instant_between(prev.t_s, pose.t_s),
            available_s: pose.t_s,
            p_g_in_b: 0.5 * (prev.p_g_in_b + pose.p_g_in_b),
            r_g_in_b: so3_exp(&(0.5 * step)) * prev.r_g_in_b,
            twist: Twist {
                v: (pose.p_g_in_b - prev.p_g_in_b) / dt,
                omega: step / dt,
            },
        })
    }

    fn delay_s(&self, dt_s: f64) -> f64 {
        0.5 * dt_s
    }

    fn describe(&self) -> String {
        "difference".to_string()
    }
}
