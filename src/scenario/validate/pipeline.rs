//! `[pipeline]` (the estimator, aggregation and thresholds) and `[physics]`.

use crate::estimate::{EstimatorConfig, EstimatorKind, FitMode, DEFAULT_ORDER, DEFAULT_WINDOW_S};
use crate::pipeline::PipelineConfig;

use super::ctx::{not_applicable, Ctx, MM};
use crate::scenario::error::ScenarioError;
use crate::scenario::model::PhysicsSpec;
use crate::scenario::schema::{RawPhysics, RawPipeline, S};
use crate::sim::LineFriction;
use crate::text_pos::SpannedChecks;

pub(super) fn pipeline(
    cx: &Ctx<'_>,
    raw: &RawPipeline,
    n: usize,
) -> Result<PipelineConfig, ScenarioError> {
    let defaults = PipelineConfig::default();
    let estimator = match raw.estimator.as_ref().map(|e| *e.get_ref()) {
        Some(EstimatorKind::Difference) => {
            let ctx = "estimator = \"difference\" (it belongs to \"savitzky-golay\")";
            not_applicable(cx, &raw.window_s, "pipeline.window_s", ctx)?;
            not_applicable(cx, &raw.order, "pipeline.order", ctx)?;
            not_applicable(cx, &raw.mode, "pipeline.mode", ctx)?;
            not_applicable(
                cx,
                &raw.localization_window_s,
                "pipeline.localization_window_s",
                ctx,
            )?;
            EstimatorConfig::Difference
        }
        None | Some(EstimatorKind::SavitzkyGolay) => {
            let (dw, dord, dmode) = match EstimatorConfig::default() {
                EstimatorConfig::SavitzkyGolay {
                    window_s,
                    order,
                    mode,
                } => (window_s, order, mode),
                EstimatorConfig::Difference => (DEFAULT_WINDOW_S, DEFAULT_ORDER, FitMode::Causal),
            };
            let window_s = match &raw.window_s {
                Some(v) => cx.positive(v, "pipeline.window_s")?,
                None => dw,
            };
            let order = match &raw.order {
                Some(v) => cx.int_in(v, "pipeline.order", 1, 4, "a polynomial order 1 to 4")?,
                None => dord,
            };
            let mode = raw.mode.as_ref().map_or(dmode, |m| *m.get_ref());
            EstimatorConfig::SavitzkyGolay {
                window_s,
                order,
                mode,
            }
        }
    };
    let localization_window_s = match (&raw.localization_window_s, estimator) {
        (_, EstimatorConfig::Difference) => None,
        (Some(v), _) => Some(cx.positive(v, "pipeline.localization_window_s")?),
        (None, _) => defaults.localization_window_s,
    };
    let aggregate = raw
        .aggregate
        .as_ref()
        .map_or(defaults.aggregate, |a| *a.get_ref());
    let gate_on_sensed = raw
        .gate_on_sensed
        .as_ref()
        .map_or(defaults.gate_on_sensed, |g| *g.get_ref());
    let window_q_s = match &raw.window_q_s {
        Some(v) => Some(cx.non_negative(v, "pipeline.window_q_s")?),
        None => defaults.window_q_s,
    };
    let epsilon_m = match &raw.epsilon_mm {
        Some(v) => {
            let values = v.get_ref();
            if values.len() != n {
                return Err(cx.err(
                    v.span(),
                    "pipeline.epsilon_mm",
                    format!(
                        "needs one threshold per segment of the robot ({n}), got {}",
                        values.len()
                    ),
                ));
            }
            let mut eps = Vec::with_capacity(n);
            for (k, x) in values.iter().enumerate() {
                eps.push(cx.positive(x, &format!("pipeline.epsilon_mm[{}]", k + 1))? * MM);
            }
            Some(eps)
        }
        None => defaults.epsilon_m,
    };
    let contact_anchor = raw
        .contact_anchor
        .as_ref()
        .map_or(defaults.contact_anchor, |a| *a.get_ref());
    Ok(PipelineConfig {
        estimator,
        localization_window_s,
        aggregate,
        gate_on_sensed,
        window_q_s,
        epsilon_m,
        zeta_rad_s: None,
        contact_anchor,
        guard: Default::default(),
    })
}

pub(super) fn physics(cx: &Ctx<'_>, raw: &RawPhysics) -> Result<PhysicsSpec, ScenarioError> {
    Ok(PhysicsSpec {
        dt_s: match &raw.dt_s {
            Some(v) => Some(cx.positive(v, "physics.dt_s")?),
            None => None,
        },
        solver_iterations: match &raw.solver_iterations {
            Some(v) => Some(cx.int_at_least(v, "physics.solver_iterations", 1)?),
            None => None,
        },
        actuation_yield: match &raw.actuation_yield {
            Some(v) => Some(cx.positive(v, "physics.actuation_yield")?),
            None => None,
        },
        line_friction: match &raw.line_friction {
            Some(v) => Some(line_friction(cx, v)?),
            None => None,
        },
        tip_payload_kg: match &raw.tip_payload_g {
            Some(v) => Some(1e-3 * cx.non_negative(v, "physics.tip_payload_g")?),
            None => None,
        },
    })
}

/// `line_friction = "off" | "robot" | μ`: ideal lines, the robot file's coefficients, or one
/// Coulomb coefficient in [0, 1] for every line.
fn line_friction(cx: &Ctx<'_>, v: &S<toml::Value>) -> Result<LineFriction, ScenarioError> {
    const FIELD: &str = "physics.line_friction";
    let bad = |got: String| {
        cx.err(
            v.span(),
            FIELD,
            format!(
                "must be \"off\" (ideal lines), \"robot\" (the robot file's coefficients) or a \
                 Coulomb coefficient in [0, 1], got {got}"
            ),
        )
    };
    let mu = match v.get_ref() {
        toml::Value::String(s) if s == "off" => return Ok(LineFriction::Off),
        toml::Value::String(s) if s == "robot" => return Ok(LineFriction::Robot),
        toml::Value::String(s) => return Err(bad(format!("{s:?}"))),
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(bad(other.to_string())),
    };
    if (0.0..=1.0).contains(&mu) {
        Ok(LineFriction::Coulomb(mu))
    } else {
        Err(bad(mu.to_string()))
    }
}
