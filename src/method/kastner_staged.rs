//! `kastner-staged`: `kastner` in two stages, the fastest alarm and then the segment. Eq 12's
//! filtered force derivative crosses its level within a few samples of a contact, on the
//! touched segment's lines and on every proximal segment's alike (eq 11's force, over its own
//! level, catches the slow contacts the derivative misses); the segment is chosen a moment
//! later (`change_delay_s`) as the one whose point force best explains how the whole robot's
//! residual changed across the alarm (`kastner:criterion=either,attribution=change`,
//! `src/method/kastner/change.rs`). Its defaults are the ones chosen on calibration seeds
//! (docs/methods.md, "`kastner-staged`").

use super::kastner::{
    PARAM_CHANGE_BASELINE_S, PARAM_CHANGE_DELAY_S, PARAM_CHANGE_EVIDENCE, PARAM_CHANGE_MARGIN,
    PARAM_LEVEL, PARAM_LINE_FRICTION, PARAM_PRESLIDING_MM,
};
use super::{BuildContext, Built, MethodConfig, MethodInfo, Params};
use crate::detect::Detection;
use crate::localize::Localization;
use crate::method::Localizer;
use crate::pipeline::PipelineError;
use crate::sample::Sample;

pub static KASTNER_STAGED: MethodInfo = MethodInfo {
    name: "kastner-staged",
    summary: "kastner's fastest alarm (eq 12, the load cells' filtered force derivative, or eq \
              11's force), then the touched segment from how the residual changed across it, \
              75 ms later, and its disk from the same fit beyond segment 1, beam's on it (needs \
              load cells)",
    params: &[
        PARAM_LEVEL,
        PARAM_CHANGE_DELAY_S,
        PARAM_CHANGE_BASELINE_S,
        PARAM_CHANGE_EVIDENCE,
        PARAM_CHANGE_MARGIN,
        PARAM_LINE_FRICTION,
        PARAM_PRESLIDING_MM,
    ],
    threshold: Some("level"),
    needs_load_cells: true,
    build,
};

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    // Its parameters are kastner's, under the same names and defaults.
    let given = params.text();
    let text = match given.is_empty() {
        true => "kastner:criterion=either,attribution=change".to_string(),
        false => format!("kastner:criterion=either,attribution=change,{given}"),
    };
    let config = MethodConfig::parse(&text)?;
    let built = (config.info.build)(ctx, &config.params)?;
    // Segment 1's disk from `beam` (the load cells cannot tell its disks apart), where it builds.
    let beam = MethodConfig::parse(&format!(
        "beam:line_friction={}",
        params.choice("line_friction").unwrap_or("off")
    ))?;
    let segment_1 = (beam.info.build)(ctx, &beam.params)
        .ok()
        .and_then(|b| b.localizer);
    Ok(Built {
        localizer: built
            .localizer
            .map(|beyond| Box::new(Staged { segment_1, beyond }) as Box<dyn Localizer>),
        ..built
    })
}

/// Segment 1's answers from one localizer, the others' from another.
struct Staged {
    segment_1: Option<Box<dyn Localizer>>,
    beyond: Box<dyn Localizer>,
}

impl Staged {
    fn of(&mut self, k: usize) -> Option<&mut Box<dyn Localizer>> {
        match k {
            1 => self.segment_1.as_mut(),
            _ => Some(&mut self.beyond),
        }
    }
}

impl Localizer for Staged {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        if let Some(l) = &mut self.segment_1 {
            l.push(sample)?;
        }
        self.beyond.push(sample)
    }

    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        self.of(k).map_or(Ok(None), |l| l.localize(k, detection))
    }

    fn poll(&mut self, k: usize) -> Result<Option<Localization>, PipelineError> {
        self.of(k).map_or(Ok(None), |l| l.poll(k))
    }

    fn belief(&self, k: usize) -> Result<Option<Localization>, PipelineError> {
        match k {
            1 => self.segment_1.as_ref().map_or(Ok(None), |l| l.belief(k)),
            _ => self.beyond.belief(k),
        }
    }
}
