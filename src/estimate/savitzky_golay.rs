//! A local polynomial (Savitzky–Golay) fit on SE(3) over a window in seconds.
//!
//! Position components are fitted directly; orientation is fitted in the tangent space at the
//! sample nearest the evaluation instant, φ_j = log(R_j·R_refᵀ), and mapped back exactly:
//! R(t) = exp(φ(t))·R_ref, ω = J_l(φ)·φ̇. The fit uses the real sample times, so irregular
//! sampling and dropouts need no resampling.

use super::{EstimatorError, RelativePose, SensedTwist, TwistEstimator};
use crate::math::{so3_exp, so3_left_jacobian, so3_log, Vec3};
use crate::screw::Twist;
use nalgebra::DMatrix;
use std::collections::VecDeque;

/// Where in its window the fit is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitMode {
    /// At the newest sample: no look-ahead, but the end of a polynomial fit is its noisiest point.
    Causal,
    /// At the window's centre: the least noisy point, at a look-ahead of half the window.
    #[serde(alias = "centered")]
    Centred,
}

/// A streaming Savitzky–Golay twist estimator.
#[derive(Debug, Clone)]
pub struct SavitzkyGolay {
    window_s: f64,
    order: usize,
    mode: FitMode,
    buffer: VecDeque<RelativePose>,
}

/// A window counts as full once the samples span this fraction of it (a dropout at its edge
/// must not stall the estimator).
const MIN_COVERAGE: f64 = 0.9;

impl SavitzkyGolay {
    pub fn new(window_s: f64, order: usize, mode: FitMode) -> Result<Self, EstimatorError> {
        if !(window_s.is_finite() && window_s > 0.0) {
            return Err(EstimatorError::BadWindow { window_s });
        }
        if !(1..=4).contains(&order) {
            return Err(EstimatorError::BadOrder { order });
        }
        Ok(Self {
            window_s,
            order,
            mode,
            buffer: VecDeque::new(),
        })
    }

    /// Evaluation instant for a window whose newest sample is at `t_new`.
    fn eval_time(&self, t_new: f64) -> f64 {
        match self.mode {
            FitMode::Causal => t_new,
            FitMode::Centred => t_new - 0.5 * self.window_s,
        }
    }

    fn fit(&self, t_e: f64) -> Option<SensedTwist> {
        let m = self.buffer.len();
        if m < self.order + 2 {
            return None;
        }
        let reference = self
            .buffer
            .iter()
            .min_by(|a, b| (a.t_s - t_e).abs().total_cmp(&(b.t_s - t_e).abs()))?;
        let r_ref_t = reference.r_g_in_b.transpose();
        // Least squares by the normal equations: (VᵀV)c = VᵀX with V the Vandermonde matrix in
        // normalised time s = (t − t_e)/W ∈ [−1, 1], where VᵀV (at most 5 × 5) is well
        // conditioned; Cholesky fails only for fewer distinct times than coefficients.
        let w = self.window_s;
        let n = self.order + 1;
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

impl TwistEstimator for SavitzkyGolay {
    fn push(&mut self, pose: &RelativePose) -> Option<SensedTwist> {
        if let Some(last) = self.buffer.back() {
            // Negated on purpose: a NaN instant is rejected too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(pose.t_s > last.t_s) {
                return None;
            }
        }
        self.buffer.push_back(*pose);
        let t_e = self.eval_time(pose.t_s);
        let half = match self.mode {
            FitMode::Causal => self.window_s,
            FitMode::Centred => 0.5 * self.window_s,
        };
        // Keep samples in [t_e − half, newest], with a hair of slack for float sample times.
        let oldest_kept = t_e - half - 1e-9 * self.window_s;
        while self.buffer.front().is_some_and(|s| s.t_s < oldest_kept) {
            self.buffer.pop_front();
        }
        let span = pose.t_s - self.buffer.front()?.t_s;
        if span < MIN_COVERAGE * self.window_s {
            return None;
        }
        self.fit(t_e)
    }

    fn delay_s(&self, _dt_s: f64) -> f64 {
        match self.mode {
            FitMode::Causal => 0.0,
            FitMode::Centred => 0.5 * self.window_s,
        }
    }

    fn describe(&self) -> String {
        let mode = match self.mode {
            FitMode::Causal => "causal",
            FitMode::Centred => "centred",
        };
        format!(
            "savitzky-golay({mode}, order {}, {:.3} s)",
            self.order, self.window_s
        )
    }
}
