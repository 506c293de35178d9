//! The helpers every part of a scene's validation shares: [`Ctx`], which turns a span into a
//! [`ScenarioError::Invalid`] at the right line and column, and the checks on values common to
//! several tables.

use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use crate::text_pos::SpannedChecks;

use crate::math::Vec3;
use crate::sample::Psi;

use crate::scenario::error::{line_column, ScenarioError};

pub(super) const MM: f64 = 1e-3;

/// Largest rotation-vector angle accepted, degrees: one full turn (as for sensor mounts).
const MAX_ROTATION_DEG: f64 = 360.0;

/// Builds [`ScenarioError::Invalid`] values for one file.
pub(super) struct Ctx<'a> {
    pub(super) text: &'a str,
    pub(super) path: &'a Path,
}

impl SpannedChecks for Ctx<'_> {
    type Error = ScenarioError;

    fn err(&self, span: Range<usize>, field: &str, message: String) -> ScenarioError {
        let (line, column) = line_column(self.text, span.start);
        ScenarioError::Invalid {
            path: self.path.to_path_buf(),
            line,
            column,
            field: field.to_owned(),
            message,
        }
    }
}

impl Ctx<'_> {
    pub(super) fn missing(&self, span: Range<usize>, field: &str, why: &str) -> ScenarioError {
        self.err(span, field, format!("is required{why}"))
    }

    /// A rotation vector in degrees → rad, its angle at most one turn.
    pub(super) fn rotation(
        &self,
        v: &Spanned<[f64; 3]>,
        field: &str,
    ) -> Result<Vec3, ScenarioError> {
        let r = self.finite3(v, field)?;
        let angle = r.norm();
        if angle > MAX_ROTATION_DEG {
            return Err(self.err(
                v.span(),
                field,
                format!(
                    "the rotation vector's angle must be at most {MAX_ROTATION_DEG}°, got {angle}°"
                ),
            ));
        }
        Ok(r.map(f64::to_radians))
    }

    /// An integer in `lo..=hi`; `what` describes the range for the message.
    pub(super) fn int_in(
        &self,
        v: &Spanned<i64>,
        field: &str,
        lo: usize,
        hi: usize,
        what: &str,
    ) -> Result<usize, ScenarioError> {
        let x = *v.get_ref();
        match usize::try_from(x) {
            Ok(u) if (lo..=hi).contains(&u) => Ok(u),
            _ => Err(self.err(v.span(), field, format!("must be {what}, got {x}"))),
        }
    }

    /// `x ≥ lo` as a usize.
    pub(super) fn int_at_least(
        &self,
        v: &Spanned<i64>,
        field: &str,
        lo: usize,
    ) -> Result<usize, ScenarioError> {
        self.int_in(v, field, lo, usize::MAX, &format!("at least {lo}"))
    }

    /// ψ from `[θ_L1, δ1, θ_L2, δ2, …]` in degrees, exactly two numbers per segment.
    pub(super) fn psi(
        &self,
        v: &Spanned<Vec<Spanned<f64>>>,
        field: &str,
        n_segments: usize,
    ) -> Result<Vec<Psi>, ScenarioError> {
        let values = v.get_ref();
        if values.len() != 2 * n_segments {
            return Err(self.err(
                v.span(),
                field,
                format!(
                    "needs 2 × {n_segments} = {} numbers (θ_L, δ of each segment of the robot, \
                     degrees), got {}",
                    2 * n_segments,
                    values.len()
                ),
            ));
        }
        let mut deg = Vec::with_capacity(values.len());
        for (i, x) in values.iter().enumerate() {
            let at = format!("{field}[{}]", i + 1);
            let d = self.finite(x, &at)?;
            if let Some(why) = Psi::deg_pair_problem(i, d) {
                return Err(self.err(x.span(), &at, why));
            }
            deg.push(d);
        }
        Ok(Psi::from_deg_pairs(&deg))
    }
}

/// A key given where it does not apply.
pub(super) fn not_applicable<T>(
    cx: &Ctx<'_>,
    v: &Option<Spanned<T>>,
    field: &str,
    context: &str,
) -> Result<(), ScenarioError> {
    match v {
        Some(v) => Err(cx.err(v.span(), field, format!("does not apply to {context}"))),
        None => Ok(()),
    }
}
