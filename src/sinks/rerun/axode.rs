//! A segment's axode over time: every sample's ISA is one row of its entity, a short line
//! through its point along ω̂, at the sample's instant.
//!
//! Rerun shows an entity's latest row unless the view gives it a visible time range. The
//! blueprint (`blueprint.rs`) gives these entities one of the segment's detection window, so the
//! 3-D view shows the axes of the last window (the ruled surface being swept now) beside the
//! robot's present pose; the recording holds every axis, and widening the range in the viewer
//! shows the whole run's. Rows are sent as columns every [`SEND_EVERY`] samples (see
//! `columns.rs` for why).

use super::layout;
use super::style::{self, Rgba, TIMELINE};
use super::RerunError;
use crate::math::Iso3;
use crate::robot::Robot;
use crate::screw::Isa;
use ::rerun::{RecordingStream, TimeColumn};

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

/// A gated axis is drawn this fraction of an open-gate axis's length.
const GATED_LENGTH_FRACTION: f64 = 0.4;

/// One segment's expected or sensed axode.
#[derive(Debug)]
pub struct AxodeTrail {
    path: String,
    colour: Rgba,
    /// Whether the entity's look (the line radius) is logged.
    styled: bool,
    /// Rows not sent yet: instant, line, colour.
    times_s: Vec<f64>,
    strips: Vec<[[f32; 3]; 2]>,
    colours: Vec<Rgba>,
}

impl AxodeTrail {
    fn new(path: String, colour: Rgba) -> Self {
        Self {
            path,
            colour,
            styled: false,
            times_s: Vec::with_capacity(SEND_EVERY),
            strips: Vec::with_capacity(SEND_EVERY),
            colours: Vec::with_capacity(SEND_EVERY),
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
        if !self.styled {
            self.styled = true;
            let look = ::rerun::LineStrips3D::update_fields().with_radii([style::AXODE_RADIUS_M]);
            rec.log_static(self.path.as_str(), &look)
                .map_err(RerunError::log)?;
        }
        let a = point.coords - dir * half_m;
        let b = point.coords + dir * half_m;
        self.times_s.push(t_s);
        self.strips.push([style::v3(&a), style::v3(&b)]);
        self.colours
            .push(if gate_open { self.colour } else { style::GATED });
        if self.times_s.len() >= SEND_EVERY {
            self.flush(rec)?;
        }
        Ok(())
    }

    /// Sends the pending rows, one line each.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.times_s.is_empty() {
            return Ok(());
        }
        let columns = ::rerun::LineStrips3D::update_fields()
            .with_strips(self.strips.drain(..))
            .with_colors(self.colours.drain(..))
            .columns_of_unit_batches()
            .map_err(RerunError::log)?;
        let times = TimeColumn::new_duration_secs(TIMELINE, self.times_s.drain(..));
        rec.send_columns(self.path.as_str(), [times], columns)
            .map_err(RerunError::log)
    }
}
