//! The reference form of the local polynomial (Savitzky–Golay) fit on SE(3): every estimate
//! refits its whole window. It is what the streaming [`super::SavitzkyGolay`] replaced (and is
//! tested against): O(window) logarithms per sample, but the tangent space of every fit at the
//! sample nearest its evaluation instant.
//!
//! Position components are fitted directly; orientation is fitted in the tangent space at the
//! sample nearest the evaluation instant, φ_j = log(R_j·R_refᵀ), and mapped back exactly:
//! R(t) = exp(φ(t))·R_ref, ω = J_l(φ)·φ̇. The fit uses the real sample times, so irregular
//! sampling and dropouts need no resampling.

use super::{EstimatorError, FitMode, FitWindow, RelativePose, SensedTwist, TwistEstimator};
use crate::math::{so3_exp, so3_left_jacobian, so3_log, Vec3};
use crate::screw::Twist;
use nalgebra::DMatrix;
use std::collections::VecDeque;

/// A Savitzky–Golay twist estimator that refits its window on every sample.
#[derive(Debug, Clone)]
pub struct SavitzkyGolayRefit {
    window: FitWindow,
    buffer: VecDeque<RelativePose>,
}

impl SavitzkyGolayRefit {
    pub fn new(window_s: f64, order: usize, mode: FitMode) -> Result<Self, EstimatorError> {
        Ok(Self {
            window: FitWindow::new(window_s, order, mode)?,
            buffer: VecDeque::new(),
        })
    }

    fn fit(&self, t_e: f64) -> Option<SensedTwist> {
        let reference = self
            .buffer
            .iter()
            .min_by(|a, b| (a.t_s - t_e).abs().total_cmp(&(b.t_s - t_e).abs()))?;
        let r_ref_t = reference.r_g_in_b.transpose();
        // Least squares by the normal equations: (VᵀV)c = VᵀX with V the Vandermonde matrix in
        // normalised time s = (t − t_e)/W ∈ [−1, 1], where VᵀV (at most 5 × 5) is well
        // conditioned; Cholesky fails only for fewer distinct times than coefficients.
        let w = self.window.window_s;
        let n = self.window.order + 1;
        let mut gram = DMatrix::<f64>::zeros(n, n);
        let mut rhs = DMatrix::<f64>::zeros(n, 6);
        let mut powers = [0.0; 5];
        for sample in &self.buffer {
            let s = (sample.t_s - t_e) / w;
            powers[0] = 1.0;
            for i in 1..n {
                powers[i] = powers[i - 1] * s;
            }
            let phi = so3_log(&(sample.r_g_in_b * r_ref_t));
            let x = [
                sample.p_g_in_b.x,
                sample.p_g_in_b.y,
                sample.p_g_in_b.z,
                phi.x,
                phi.y,
                phi.z,
            ];
            for i in 0..n {
                for j in 0..n {
                    gram[(i, j)] += powers[i] * powers[j];
                }
                for (c, xc) in x.iter().enumerate() {
                    rhs[(i, c)] += powers[i] * xc;
                }
            }
        }
        let coef = gram.cholesky()?.solve(&rhs);
        let row =
            |i: usize, c0: usize| Vec3::new(coef[(i, c0)], coef[(i, c0 + 1)], coef[(i, c0 + 2)]);
        let phi = row(0, 3);
        let phi_dot = row(1, 3) / w;
        let newest = self.buffer.back()?.t_s;
        Some(SensedTwist {
            t_s: t_e,
            available_s: newest,
            p_g_in_b: row(0, 0),
            r_g_in_b: so3_exp(&phi) * reference.r_g_in_b,
            twist: Twist {
                v: row(1, 0) / w,
                omega: so3_left_jacobian(&phi) * phi_dot,
            },
        })
    }
}

impl TwistEstimator for SavitzkyGolayRefit {
    fn push(&mut self, pose: &RelativePose) -> Option<SensedTwist> {
        if let Some(last) = self.buffer.back() {
            // Negated on purpose: a NaN instant is rejected too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(pose.t_s > last.t_s) {
                return None;
            }
        }
        self.buffer.push_back(*pose);
        let t_e = self.window.eval_time(pose.t_s);
        let oldest_kept = self.window.oldest_kept(t_e);
        while self.buffer.front().is_some_and(|s| s.t_s < oldest_kept) {
            self.buffer.pop_front();
        }
        let span = pose.t_s - self.buffer.front()?.t_s;
        if !self.window.is_full(self.buffer.len(), span) {
            return None;
        }
        self.fit(t_e)
    }

    fn delay_s(&self, _dt_s: f64) -> f64 {
        self.window.delay_s()
    }

    fn describe(&self) -> String {
        format!("{} (refit)", self.window.describe())
    }
}
