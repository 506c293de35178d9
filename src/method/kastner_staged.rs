//! `kastner-staged`: `kastner` in two stages, the fastest alarm and then the segment. Eq 12's
//! filtered force derivative crosses its level within a few samples of a contact, on the
//! touched segment's lines and on every proximal segment's alike (eq 11's force, over its own
//! level, catches the slow contacts the derivative misses); the segment is chosen a moment
//! later (`change_delay_s`) as the one whose point force best explains how the whole robot's
//! residual changed across the alarm (`kastner:criterion=either,attribution=change`,
//! `src/method/kastner/change.rs`). Its defaults are the ones chosen on calibration seeds
//! (docs/methods.md, "`kastner-staged`").

use super::kastner::{
    DEFAULT_CHANGE_BASELINE_S, DEFAULT_CHANGE_DELAY_S, DEFAULT_CHANGE_EVIDENCE,
    DEFAULT_CHANGE_MARGIN, DEFAULT_LEVEL, DEFAULT_PRESLIDING_MM,
};
use super::{Bound, BuildContext, Built, MethodConfig, MethodInfo, ParamKind, ParamSpec, Params};
use crate::detect::Detection;
use crate::localize::Localization;
use crate::method::Localizer;
use crate::pipeline::PipelineError;
use crate::sample::Sample;

pub static KASTNER_STAGED: MethodInfo = MethodInfo {
    name: "kastner-staged",
    summary: "kastner's fastest alarm (eq 12, the load cells' filtered force derivative, or eq \
              11's force), then the touched segment from how the residual changed across it, \
              75 ms later (needs load cells); no localization",
    params: &[
        ParamSpec {
            name: "level",
            kind: ParamKind::Float(Bound::Positive),
            default: "3",
            help: "detection level, in units of eq 12's and eq 11's largest free-motion values \
                   on the calibration seeds",
        },
        ParamSpec {
            name: "change_delay_s",
            kind: ParamKind::Float(Bound::NonNegative),
            default: "0.075",
            help: "how long after the alarm the touched segment is chosen, s (the detection \
                   comes that much later)",
        },
        ParamSpec {
            name: "change_baseline_s",
            kind: ParamKind::Float(Bound::Positive),
            default: "0.1",
            help: "the residual's change is taken from this long before the alarm, s (the \
                   noise calibration is for 0.1 with the delay 0.075)",
        },
        ParamSpec {
            name: "change_evidence",
            kind: ParamKind::Float(Bound::NonNegative),
            default: "16",
            help: "how much more of the weighed change the best contact must explain than no \
                   contact does for the alarm to stand, unless eq 11's force is over the level \
                   too (χ² units; 0: every alarm stands)",
        },
        ParamSpec {
            name: "change_margin",
            kind: ParamKind::Float(Bound::Positive),
            default: "9",
            help: "how much more of the weighed change a more proximal segment may leave \
                   unexplained than the best hypothesis and still be blamed (χ² units)",
        },
        ParamSpec {
            name: "line_friction",
            kind: ParamKind::Choice(&["off", "robot"]),
            default: "off",
            help: "the free-motion model's lines: ideal (off) or rubbing by the robot file's \
                   friction (robot; for scenes that turn [physics] line_friction on)",
        },
        ParamSpec {
            name: "presliding_mm",
            kind: ParamKind::Float(Bound::Positive),
            default: "0.2",
            help: "line_friction = robot: the lines' presliding length, mm",
        },
    ],
    threshold: Some("level"),
    needs_load_cells: true,
    build,
};

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let text = format!(
        "kastner:criterion=either,attribution=change,level={},change_delay_s={},\
         change_baseline_s={},change_evidence={},change_margin={},line_friction={},presliding_mm={}",
        params.f64("level").unwrap_or(DEFAULT_LEVEL),
        params
            .f64("change_delay_s")
            .unwrap_or(DEFAULT_CHANGE_DELAY_S),
        params
            .f64("change_baseline_s")
            .unwrap_or(DEFAULT_CHANGE_BASELINE_S),
        params
            .f64("change_evidence")
            .unwrap_or(DEFAULT_CHANGE_EVIDENCE),
        params.f64("change_margin").unwrap_or(DEFAULT_CHANGE_MARGIN),
        params.choice("line_friction").unwrap_or("off"),
        params.f64("presliding_mm").unwrap_or(DEFAULT_PRESLIDING_MM),
    );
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
