//! The window of a Savitzky–Golay fit: which samples it holds, when it counts as full and where
//! it is evaluated. Shared by the streaming fit and its reference refit, so both treat dropouts,
//! irregular sample times and the window's edges alike.

use super::EstimatorError;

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

/// A window counts as full once the samples span this fraction of it (a dropout at its edge
/// must not stall the estimator).
const MIN_COVERAGE: f64 = 0.9;

/// A fit's window in seconds, its polynomial order and where it is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitWindow {
    pub window_s: f64,
    pub order: usize,
    pub mode: FitMode,
}

impl FitWindow {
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
        })
    }

    /// Evaluation instant for a window whose newest sample is at `t_new`.
    pub fn eval_time(&self, t_new: f64) -> f64 {
        match self.mode {
            FitMode::Causal => t_new,
            FitMode::Centred => t_new - 0.5 * self.window_s,
        }
    }

    /// The oldest sample instant kept for an evaluation at `t_e`: samples in
    /// [t_e − half, newest] (half the window centred, all of it causal), with a hair of slack
    /// for float sample times.
    pub fn oldest_kept(&self, t_e: f64) -> f64 {
        let half = match self.mode {
            FitMode::Causal => self.window_s,
            FitMode::Centred => 0.5 * self.window_s,
        };
        t_e - half - 1e-9 * self.window_s
    }

    /// Whether `m` samples spanning `span_s` are enough to fit: more samples than coefficients
    /// and most of the window covered.
    pub fn is_full(&self, m: usize, span_s: f64) -> bool {
        span_s >= MIN_COVERAGE * self.window_s && m >= self.order + 2
    }

    /// The look-ahead of its estimates, s.
    pub fn delay_s(&self) -> f64 {
        match self.mode {
            FitMode::Causal => 0.0,
            FitMode::Centred => 0.5 * self.window_s,
        }
    }

    pub fn describe(&self) -> String {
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
