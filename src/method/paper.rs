//! `paper`: Bajo & Simaan (2012), Algorithm 1 (detection by the screw motion deviation μ_k) and
//! Algorithm 2 (localization by the candidates' constrained ISAs), as the pipeline has always
//! run them. Its parameters go on top of the scene's `[pipeline]` (or `axode replay`'s flags).

use super::{
    Bound, BuildContext, Built, MethodError, MethodInfo, ParamKind, ParamSpec, Params, MAX_SPAN_S,
};
use crate::estimate::{EstimatorConfig, FitMode};
use crate::localize::{Aggregate, ContactAnchor};
use crate::pipeline::{
    PaperDetector, PaperLocalizer, PipelineConfig, PipelineError, DEFAULT_LOCALIZATION_WINDOW_S,
};

pub static PAPER: MethodInfo = MethodInfo {
    name: "paper",
    summary: "Bajo & Simaan 2012: Algorithm 1 (SMD μ_k over ε_k for Q with ‖ω‖ > ζ_k) and \
              Algorithm 2 (the disk whose constrained model's ISAs stay closest)",
    params: PARAMS,
    threshold: Some("epsilon_mm"),
    needs_load_cells: false,
    build,
};

const SG_ONLY: [&str; 4] = ["window_s", "order", "centred", "localization_window_s"];

static PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "estimator",
        kind: ParamKind::Choice(&["savitzky-golay", "difference"]),
        default: "the scene's (savitzky-golay)",
        help: "twist estimator of eqs 23–24's relative poses",
    },
    ParamSpec {
        name: "window_s",
        kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
        default: "0.6",
        help: "Savitzky–Golay window of detection, s",
    },
    ParamSpec {
        name: "order",
        kind: ParamKind::Int { min: 1, max: 4 },
        default: "2",
        help: "Savitzky–Golay polynomial order",
    },
    ParamSpec {
        name: "centred",
        kind: ParamKind::Bool,
        default: "false",
        help: "evaluate fits at the window's centre (half a window of look-ahead)",
    },
    ParamSpec {
        name: "localization_window_s",
        kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
        default: "0.4",
        help: "Savitzky–Golay window of the twists Algorithm 2 scores, s",
    },
    ParamSpec {
        name: "epsilon_mm",
        kind: ParamKind::FloatPerSegment(Bound::above(0.0, 1e4)),
        default: "the robot file's ε_k",
        help: "SMD threshold ε_k, mm",
    },
    ParamSpec {
        name: "zeta_deg_s",
        kind: ParamKind::FloatPerSegment(Bound::within(0.0, 1e6)),
        default: "the robot file's ζ_k",
        help: "gate: detection needs the model's ‖ω‖ > ζ_k, °/s",
    },
    ParamSpec {
        name: "q_s",
        kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
        default: "the robot file's Q_k",
        help: "detection window Q: μ_k must stay over ε_k this long, s",
    },
    ParamSpec {
        name: "gate_sensed",
        kind: ParamKind::Bool,
        default: "false",
        help: "also require the sensed ‖ω̄‖ > ζ_k",
    },
    ParamSpec {
        name: "aggregate",
        kind: ParamKind::Choice(&["mean", "median"]),
        default: "mean",
        help: "how Algorithm 2 summarises a candidate's SMDs over the window",
    },
    ParamSpec {
        name: "contact_anchor",
        kind: ParamKind::Choice(&["base", "world"]),
        default: "base",
        help: "where Algorithm 2 holds the contact: in {B_k} (the paper) or in {B_1}",
    },
];

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let config = configure(ctx.pipeline, params, ctx.robot.n_segments())?;
    config.check(ctx.robot)?;
    Ok(Built {
        detector: Box::new(PaperDetector::new(ctx.robot, &config)?),
        localizer: Some(Box::new(PaperLocalizer::new(ctx.robot, &config)?)),
        pipeline: Some(config),
    })
}

/// `base` with `params` on top, for a robot of `n_segments`.
///
/// # Errors
/// A Savitzky–Golay parameter with the difference estimator (it would do nothing).
pub fn configure(
    base: &PipelineConfig,
    params: &Params,
    n_segments: usize,
) -> Result<PipelineConfig, MethodError> {
    let mut config = base.clone();
    match params.choice("estimator") {
        Some("difference") => {
            if let Some(key) = SG_ONLY.iter().find(|k| params.get(k).is_some()) {
                return Err(MethodError::Invalid {
                    method: PAPER.name.to_string(),
                    message: format!("{key} belongs to the Savitzky–Golay estimator, not to estimator=difference"),
                });
            }
            config.estimator = EstimatorConfig::Difference;
            config.localization_window_s = None;
        }
        Some(_) if config.estimator == EstimatorConfig::Difference => {
            config.estimator = EstimatorConfig::default();
            config.localization_window_s = Some(DEFAULT_LOCALIZATION_WINDOW_S);
        }
        _ => {}
    }
    match &mut config.estimator {
        EstimatorConfig::SavitzkyGolay {
            window_s,
            order,
            mode,
        } => {
            *window_s = params.f64("window_s").unwrap_or(*window_s);
            *order = params.u64("order").map_or(*order, |o| o as usize);
            if let Some(centred) = params.bool("centred") {
                *mode = if centred {
                    FitMode::Centred
                } else {
                    FitMode::Causal
                };
            }
            if let Some(w) = params.f64("localization_window_s") {
                config.localization_window_s = Some(w);
            }
        }
        EstimatorConfig::Difference => {
            if let Some(key) = SG_ONLY.iter().find(|k| params.get(k).is_some()) {
                return Err(MethodError::Invalid {
                    method: PAPER.name.to_string(),
                    message: format!(
                        "{key} belongs to the Savitzky–Golay estimator; the pipeline runs \
                         backward differences (add estimator=savitzky-golay)"
                    ),
                });
            }
        }
    }
    let scaled = |key: &str, scale: f64| {
        params
            .f64_per_segment(key, n_segments)
            .map(|v| v.iter().map(|x| x * scale).collect())
    };
    if let Some(eps) = scaled("epsilon_mm", 1e-3) {
        config.epsilon_m = Some(eps);
    }
    if let Some(zeta) = scaled("zeta_deg_s", 1f64.to_radians()) {
        config.zeta_rad_s = Some(zeta);
    }
    if let Some(q) = params.f64("q_s") {
        config.window_q_s = Some(q);
    }
    if let Some(g) = params.bool("gate_sensed") {
        config.gate_on_sensed = g;
    }
    match params.choice("aggregate") {
        Some("median") => config.aggregate = Aggregate::Median,
        Some(_) => config.aggregate = Aggregate::Mean,
        None => {}
    }
    match params.choice("contact_anchor") {
        Some("world") => config.contact_anchor = ContactAnchor::World,
        Some(_) => config.contact_anchor = ContactAnchor::Base,
        None => {}
    }
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::{DEFAULT_ORDER, DEFAULT_WINDOW_S};

    #[test]
    fn the_listed_defaults_are_the_librarys() {
        let default_of = |key: &str| PARAMS.iter().find(|p| p.name == key).unwrap().default;
        assert_eq!(default_of("window_s"), DEFAULT_WINDOW_S.to_string());
        assert_eq!(default_of("order"), DEFAULT_ORDER.to_string());
        assert_eq!(
            default_of("localization_window_s"),
            DEFAULT_LOCALIZATION_WINDOW_S.to_string()
        );
        let d = PipelineConfig::default();
        assert_eq!(default_of("aggregate"), "mean");
        assert_eq!(d.aggregate, Aggregate::Mean);
        assert_eq!(d.contact_anchor, ContactAnchor::Base);
    }
}
