//! An axode that builds up: every sample's ISA stays drawn as a short line through its point.
//!
//! Rerun shows an entity's latest value, so a single entity would show one axis at a time, and
//! re-logging the whole growing list every sample costs O(n²). Instead the lines are kept in
//! blocks of [`BLOCK`] samples: `…/expected/b0007` holds samples 224–255, each of its rows
//! holding the block's lines up to that sample; earlier blocks keep their last (full) state.
//! The viewer then shows at any instant every axis up to it, and the data is O(n·BLOCK). Rows
//! are sent as columns every [`SEND_EVERY`] samples (see `columns.rs` for why).

use super::layout;
use super::style::{self, Rgba, TIMELINE};
use super::RerunError;
use crate::math::Iso3;
use crate::robot::Robot;
use crate::screw::Isa;
use ::rerun::{RecordingStream, TimeColumn};

/// Samples per block entity.
const BLOCK: usize = 32;

/// ISAs whose point lies farther than this many robot lengths from the base are not drawn: near
/// rest (ω → 0) the axis runs off to infinity and would only stretch the view.
const REACH_ROBOT_LENGTHS: f64 = 1.5;

/// The same for samples with the gate closed, whose sensed axis is mostly tracker noise: kept
/// near the robot, so they show where they are without setting the view's extent.
const GATED_REACH_FRACTION: f64 = 1.0 / 3.0;

/// How one segment's axes are drawn.
#[derive(Debug, Clone, Copy)]
pub struct Sizes {
    /// Half the length of a drawn axis, m (half the segment's length).
    pub half_m: f64,
    /// How far from the origin of {W} an ISA point may lie and still be drawn, m.
    pub reach_m: f64,
}

impl Sizes {
    pub fn of(robot: &Robot, segment: usize) -> Self {
        Self {
            half_m: 0.5 * robot.segment(segment).map_or(0.0, |s| s.length_m),
            reach_m: REACH_ROBOT_LENGTHS * robot.total_length_m(),
        }
    }
}

/// Rows sent per chunk: a viewer sees new lines within this many samples.
const SEND_EVERY: usize = 16;

/// One segment's expected or sensed axode.
#[derive(Debug)]
pub struct AxodeTrail {
    path: String,
    colour: Rgba,
    block: usize,
    /// The current block's lines and colours.
    strips: Vec<[[f32; 3]; 2]>,
    colours: Vec<Rgba>,
    /// Instants of the block's rows not sent yet (the last `pending.len()` lines).
    pending: Vec<f64>,
}

/// A gated axis is drawn this fraction of an open-gate axis's length.
const GATED_LENGTH_FRACTION: f64 = 0.4;

impl AxodeTrail {
    fn new(path: String, colour: Rgba) -> Self {
        Self {
            path,
            colour,
            block: 0,
            strips: Vec::with_capacity(BLOCK),
            colours: Vec::with_capacity(BLOCK),
            pending: Vec::with_capacity(SEND_EVERY),
        }
    }

    /// `world/axode/seg{k}/expected`: the model's ISA.
    pub fn expected(k: usize) -> Self {
        Self::new(layout::axode_path(k, "expected"), style::EXPECTED)
    }

    /// `world/axode/seg{k}/sensed`: the ISA of the estimated twist.
    pub fn sensed(k: usize) -> Self {
        Self::new(layout::axode_path(k, "sensed"), style::SENSED)
    }

    fn block_path(&self) -> String {
        format!("{}/b{:04}", self.path, self.block)
    }

    /// Adds one ISA at `t_s` (expressed in the segment base frame `base`, given in {W}) as a
    /// line of half-length `sizes.half_m` along ω̂ through its point; faint when the gate was
    /// closed.
    pub fn push(
        &mut self,
        rec: &RecordingStream,
        t_s: f64,
        base: &Iso3,
        isa: &Isa,
        sizes: Sizes,
        gate_open: bool,
    ) -> Result<(), RerunError> {
        let point = base * nalgebra::Point3::from(isa.point);
        let dir = base.rotation * isa.direction;
        // A gated axis is tracker noise more than motion: shorter and paler, so that the many
        // near rest do not hide the robot and the open-gate axodes.
        let half_m = if gate_open {
            sizes.half_m
        } else {
            GATED_LENGTH_FRACTION * sizes.half_m
        };
        let reach_m = if gate_open {
            sizes.reach_m
        } else {
            GATED_REACH_FRACTION * sizes.reach_m
        };
        if !(point.coords.norm() <= reach_m && dir.iter().all(|x| x.is_finite())) {
            return Ok(());
        }
        if self.strips.len() == BLOCK {
            self.flush(rec)?;
            self.block += 1;
            self.strips.clear();
            self.colours.clear();
        }
        if self.strips.is_empty() {
            let look = ::rerun::LineStrips3D::update_fields().with_radii([style::AXODE_RADIUS_M]);
            rec.log_static(self.block_path(), &look)
                .map_err(RerunError::log)?;
        }
        let a = point.coords - dir * half_m;
        let b = point.coords + dir * half_m;
        self.strips.push([style::v3(&a), style::v3(&b)]);
        self.colours
            .push(if gate_open { self.colour } else { style::GATED });
        self.pending.push(t_s);
        if self.pending.len() >= SEND_EVERY {
            self.flush(rec)?;
        }
        Ok(())
    }

    /// Sends the pending rows, each holding the block's lines up to its own.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let n = self.strips.len();
        let first = n - self.pending.len();
        let per_row: Vec<usize> = (first + 1..=n).collect();
        let strips = per_row
            .iter()
            .flat_map(|&m| self.strips[..m].iter().copied());
        let colours = per_row
            .iter()
            .flat_map(|&m| self.colours[..m].iter().copied());
        let columns = ::rerun::LineStrips3D::update_fields()
            .with_strips(strips)
            .with_colors(colours)
            .columns(per_row.iter().copied())
            .map_err(RerunError::log)?;
        let times = TimeColumn::new_duration_secs(TIMELINE, self.pending.drain(..));
        rec.send_columns(self.block_path(), [times], columns)
            .map_err(RerunError::log)
    }
}
