//! `kastner-staged`: `kastner` in two stages, the fastest alarm and then the segment. Eq 12's
//! filtered force derivative crosses its level within a few samples of a contact, on the
//! touched segment's lines and on every proximal segment's alike (eq 11's force, over its own
//! level, catches the slow contacts the derivative misses); the segment is chosen a moment
//! later (`change_delay_s`) as the one whose point force best explains how the whole robot's
//! residual changed across the alarm (`kastner:criterion=either,attribution=change`,
//! `src/method/kastner/change.rs`), and the disk there too (segment 1's from `beam`), with the
//! force whose virtual work the load cells' residual is, `force_delay_s` after the detection
//! (`src/method/kastner/localizer.rs`). The statics' stiffness is identified from the readings
//! before the first alarm (`identify_stiffness`, `src/method/kastner/residual.rs`), so a robot
//! file 30 % off keeps the calibrated level. Its defaults are the ones chosen on calibration
//! seeds (docs/methods.md, "`kastner-staged`", "`kastner-staged`'s force" and "`kastner-staged`'s
//! stiffness").

use super::kastner::{
    self, IDENTIFY_STIFFNESS_HELP, PARAM_CHANGE_BASELINE_S, PARAM_CHANGE_DELAY_S,
    PARAM_CHANGE_EVIDENCE, PARAM_CHANGE_MARGIN, PARAM_FORCE_DELAY_S, PARAM_FORCE_FIT, PARAM_LEVEL,
    PARAM_LINE_FRICTION, PARAM_PRESLIDING_MM, PARAM_STIFFNESS_BAND, PARAM_STIFFNESS_DOUBT,
    PARAM_STIFFNESS_GUARD_S, PARAM_STIFFNESS_SCALE,
};
use super::{BuildContext, Built, MethodConfig, MethodInfo, ParamKind, ParamSpec, Params};
use crate::pipeline::PipelineError;

pub static KASTNER_STAGED: MethodInfo = MethodInfo {
    name: "kastner-staged",
    summary: "kastner's fastest alarm (eq 12, the load cells' filtered force derivative, or eq \
              11's force), then the touched segment from how the residual changed across it, \
              75 ms later, and its disk from the same fit beyond segment 1, beam's on it, with \
              the load cells' force normal to the backbone there 0.3 s after the detection, \
              its statics' stiffness identified in free motion (needs load cells)",
    params: &[
        PARAM_LEVEL,
        PARAM_CHANGE_DELAY_S,
        PARAM_CHANGE_BASELINE_S,
        PARAM_CHANGE_EVIDENCE,
        PARAM_CHANGE_MARGIN,
        PARAM_FORCE_DELAY_S,
        PARAM_FORCE_FIT,
        PARAM_LINE_FRICTION,
        PARAM_PRESLIDING_MM,
        PARAM_STIFFNESS_SCALE,
        ParamSpec {
            name: "identify_stiffness",
            kind: ParamKind::Bool,
            default: "true",
            help: IDENTIFY_STIFFNESS_HELP,
        },
        PARAM_STIFFNESS_GUARD_S,
        PARAM_STIFFNESS_BAND,
        PARAM_STIFFNESS_DOUBT,
    ],
    threshold: Some("level"),
    needs_load_cells: true,
    build,
};

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    // Segment 1's disk from `beam` (the load cells cannot tell its disks apart), where it builds.
    let beam = MethodConfig::parse(&format!(
        "beam:line_friction={},stiffness_scale={}",
        params.choice("line_friction").unwrap_or("off"),
        params.f64("stiffness_scale").unwrap_or(1.0)
    ))?;
    let segment_1 = (beam.info.build)(ctx, &beam.params)
        .ok()
        .and_then(|b| b.localizer);
    // Its parameters are kastner's, under the same names and defaults, but that it identifies
    // the stiffness unless told not to (docs/methods.md, "`kastner-staged`'s stiffness").
    let mut text = "kastner:criterion=either,attribution=change".to_string();
    if params.bool("identify_stiffness").is_none() {
        text.push_str(",identify_stiffness=true");
    }
    let given = params.text();
    if !given.is_empty() {
        text = format!("{text},{given}");
    }
    let config = MethodConfig::parse(&text)?;
    kastner::build_with(ctx, &config.params, segment_1)
}
