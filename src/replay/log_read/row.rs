//! One data row of a replay log: its cells checked and converted to a [`Sample`].

use crate::math::{Iso3, Quat};
use crate::replay::error::LogError;
use crate::sample::{BaseJoints, BaseRates, Psi, PsiDot, Sample};

use super::columns::Layout;
use super::{MAX_ABS_VALUE, QUATERNION_NORM_TOLERANCE};

/// A quaternion whose norm is within this of 1 is kept bit-for-bit rather than divided by its
/// norm, so that a unit quaternion written by [`write_log`](crate::replay::write_log) reads back
/// identical (its computed norm may be 1 ± a few ulp).
const UNIT_TO_ROUNDING: f64 = 4.0 * f64::EPSILON;

/// One data row being parsed.
pub(super) struct Row<'a> {
    pub(super) record: &'a csv::StringRecord,
    pub(super) header: &'a csv::StringRecord,
    pub(super) source_name: &'a str,
    pub(super) line: u64,
}

/// Longest cell text quoted in an error message, in chars.
const MAX_QUOTED: usize = 40;

fn quoted(text: &str) -> String {
    if text.chars().count() <= MAX_QUOTED {
        format!("{text:?}")
    } else {
        let head: String = text.chars().take(MAX_QUOTED).collect();
        format!("{head:?}… ({} chars)", text.chars().count())
    }
}

impl Row<'_> {
    fn text(&self, col: usize) -> &str {
        self.record.get(col).unwrap_or("")
    }

    fn cell_error(&self, col: usize, message: String) -> LogError {
        LogError::Cell {
            source_name: self.source_name.to_owned(),
            line: self.line,
            column: self.header.get(col).unwrap_or("").to_owned(),
            message,
        }
    }

    /// A finite number (the cell is known to be non-empty or is reported as not a number).
    fn number(&self, col: usize) -> Result<f64, LogError> {
        let text = self.text(col);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.cell_error(col, format!("not finite: {}", quoted(text)))),
            Err(_) => Err(self.cell_error(col, format!("not a number: {}", quoted(text)))),
        }
    }

    /// A robot quantity (a joint, a rate, a pose cell): finite and within ±[`MAX_ABS_VALUE`].
    /// Time is not one: a clock may count from the Unix epoch.
    fn quantity(&self, col: usize) -> Result<f64, LogError> {
        let v = self.number(col)?;
        if v.abs() > MAX_ABS_VALUE {
            return Err(self.cell_error(
                col,
                format!(
                    "{v:e} is beyond ±{MAX_ABS_VALUE:e} (a log's quantities are in m, rad and \
                     their rates; no robot's come near that)"
                ),
            ));
        }
        Ok(v)
    }

    fn present(&self, col: usize) -> Result<(), LogError> {
        if self.text(col).is_empty() {
            return Err(self.cell_error(
                col,
                "empty cell (only sensor cells may be empty, as a dropout)".to_owned(),
            ));
        }
        Ok(())
    }

    /// `t`: must be present and a finite number.
    pub(super) fn time(&self, col: usize) -> Result<f64, LogError> {
        self.present(col)?;
        self.number(col)
    }

    /// A commanded or base cell: must be present and a bounded [`quantity`](Self::quantity).
    fn required(&self, col: usize) -> Result<f64, LogError> {
        self.present(col)?;
        self.quantity(col)
    }

    /// The sample at `t_s` (already read and checked) for `n` segments, counting its sensor
    /// dropouts into `dropouts`.
    pub(super) fn sample(
        &self,
        t_s: f64,
        layout: &Layout,
        n: usize,
        dropouts: &mut usize,
    ) -> Result<Sample, LogError> {
        let mut psi = Vec::with_capacity(n);
        let mut psi_dot = Vec::with_capacity(n);
        for cols in &layout.segments {
            psi.push(Psi {
                theta_l: self.required(cols[0])?,
                delta: self.required(cols[1])?,
            });
            psi_dot.push(PsiDot {
                theta_l_dot: self.required(cols[2])?,
                delta_dot: self.required(cols[3])?,
            });
        }

        let mut sensors = vec![None; n + 1];
        for (s, cols) in &layout.sensors {
            match self.sensor(*s, cols)? {
                Some(pose) => sensors[*s] = Some(pose),
                None => *dropouts += 1,
            }
        }
        let (base, base_dot) = match layout.base {
            Some(c) => (
                BaseJoints {
                    insertion_m: self.required(c[0])?,
                    roll_rad: self.required(c[1])?,
                },
                BaseRates {
                    insertion_m_s: self.required(c[2])?,
                    roll_rad_s: self.required(c[3])?,
                },
            ),
            None => Default::default(),
        };
        let mut indicators = Vec::new();
        if !layout.indicators.is_empty() {
            indicators = vec![None; n + 1];
            for &(s, col) in &layout.indicators {
                indicators[s] = self.indicator(col)?;
            }
        }
        Ok(Sample {
            t_s,
            psi,
            psi_dot,
            base,
            base_dot,
            sensors,
            indicators,
            load_cells: Vec::new(),
        })
    }

    /// A distortion indicator's cell: empty (none this row) or a finite number ≥ 0.
    fn indicator(&self, col: usize) -> Result<Option<f64>, LogError> {
        if self.text(col).is_empty() {
            return Ok(None);
        }
        let v = self.number(col)?;
        if v < 0.0 {
            return Err(self.cell_error(col, format!("a distortion indicator is ≥ 0, not {v}")));
        }
        Ok(Some(v))
    }

    /// Sensor `s`'s pose, `None` for a dropout (all 7 cells empty).
    fn sensor(&self, s: usize, cols: &[usize; 7]) -> Result<Option<Iso3>, LogError> {
        let empty: Vec<usize> = cols
            .iter()
            .copied()
            .filter(|&c| self.text(c).is_empty())
            .collect();
        if empty.len() == cols.len() {
            return Ok(None);
        }
        if !empty.is_empty() {
            return Err(LogError::PartialDropout {
                source_name: self.source_name.to_owned(),
                line: self.line,
                sensor: s,
                empty_columns: empty
                    .iter()
                    .map(|&c| self.header.get(c).unwrap_or("").to_owned())
                    .collect(),
            });
        }
        let mut v = [0.0; 7];
        for (x, &c) in v.iter_mut().zip(cols) {
            *x = self.quantity(c)?;
        }
        let [x, y, z, qw, qx, qy, qz] = v;
        let q = nalgebra::Quaternion::new(qw, qx, qy, qz);
        let norm = q.norm();
        // Finite cells give a finite or infinite norm, never NaN; infinite is rejected here.
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            return Err(LogError::NonUnitQuaternion {
                source_name: self.source_name.to_owned(),
                line: self.line,
                sensor: s,
                norm,
            });
        }
        let q = if (norm - 1.0).abs() <= UNIT_TO_ROUNDING {
            Quat::new_unchecked(q)
        } else {
            Quat::new_unchecked(q / norm)
        };
        Ok(Some(Iso3::from_parts(
            nalgebra::Translation3::new(x, y, z),
            q,
        )))
    }
}
