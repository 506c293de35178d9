//! The pipeline's flags (`axode replay`), checked into a [`PipelineConfig`].

use anyhow::{bail, Result};
use axode::estimate::{self, EstimatorConfig, EstimatorKind, FitMode};
use axode::localize::{Aggregate, ContactAnchor};
use axode::pipeline::PipelineConfig;
use clap::Args;

#[derive(Args)]
pub struct PipelineArgs {
    /// Twist estimator.
    #[arg(long, value_enum, default_value = "savitzky-golay")]
    estimator: EstimatorKind,
    /// Savitzky–Golay window, s [default: 0.6].
    #[arg(long)]
    window_s: Option<f64>,
    /// Savitzky–Golay window of the twists Algorithm 2 scores, s (detection uses --window-s)
    /// [default: 0.4].
    #[arg(long)]
    localization_window_s: Option<f64>,
    /// Savitzky–Golay polynomial order (1–4) [default: 2].
    #[arg(long)]
    order: Option<usize>,
    /// Evaluate the fit at the window's centre (look-ahead of half the window) instead of at the
    /// newest sample.
    #[arg(long)]
    centred: bool,
    /// How Algorithm 2 summarises the SMDs of the window.
    #[arg(long, value_enum, default_value = "mean")]
    aggregate: Aggregate,
    /// Also require the sensed ‖ω̄‖ > ζ_k to enable detection.
    #[arg(long)]
    gate_sensed: bool,
    /// Detection window Q for every segment, s (default: the robot file's).
    #[arg(long)]
    q_s: Option<f64>,
    /// Thresholds ε_k, mm, one per segment, comma-separated (default: the robot file's).
    #[arg(long, value_delimiter = ',')]
    epsilon_mm: Option<Vec<f64>>,
    /// Where Algorithm 2 holds the contact frame: in the segment's base (the paper) or in the
    /// robot's base, with the segment base's sensed motion taken out.
    #[arg(long, value_enum, default_value = "base")]
    contact_anchor: ContactAnchor,
}

impl PipelineArgs {
    /// The configuration the flags describe.
    ///
    /// # Errors
    /// A Savitzky–Golay flag given with `--estimator difference` (it would do nothing).
    pub fn config(&self) -> Result<PipelineConfig> {
        let estimator = match self.estimator {
            EstimatorKind::Difference => {
                let unused = [
                    ("--window-s", self.window_s.is_some()),
                    (
                        "--localization-window-s",
                        self.localization_window_s.is_some(),
                    ),
                    ("--order", self.order.is_some()),
                    ("--centred", self.centred),
                ];
                if let Some((flag, _)) = unused.iter().find(|(_, given)| *given) {
                    bail!("{flag} belongs to the Savitzky–Golay estimator, not to --estimator difference");
                }
                EstimatorConfig::Difference
            }
            EstimatorKind::SavitzkyGolay => EstimatorConfig::SavitzkyGolay {
                window_s: self.window_s.unwrap_or(estimate::DEFAULT_WINDOW_S),
                order: self.order.unwrap_or(estimate::DEFAULT_ORDER),
                mode: if self.centred {
                    FitMode::Centred
                } else {
                    FitMode::Causal
                },
            },
        };
        let mut config = PipelineConfig::with_estimator(estimator);
        if let Some(w) = self.localization_window_s {
            config.localization_window_s = Some(w);
        }
        config.aggregate = self.aggregate;
        config.gate_on_sensed = self.gate_sensed;
        config.window_q_s = self.q_s;
        config.epsilon_m = self
            .epsilon_mm
            .as_ref()
            .map(|v| v.iter().map(|e| e * 1e-3).collect());
        config.contact_anchor = self.contact_anchor;
        Ok(config)
    }
}
