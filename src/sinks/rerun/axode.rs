//! An axode that builds up: every sample's ISA stays drawn as a short line through its point.
//!
//! Rerun shows an entity's latest value, so a single entity would show one axis at a time, and
//! re-logging the whole growing list every sample costs O(n²). Instead the lines are kept in
//! blocks of [`BLOCK`] samples: `…/expected/b0007` holds samples 224–255 and is re-logged with
//! each new line until it is full; earlier blocks keep their last (full) state. The viewer then
//! shows at any instant every axis up to it, and the cost is O(n·BLOCK).

use super::layout;
use super::style::{self, Rgba};
use super::RerunError;
use crate::math::Iso3;
use crate::robot::Robot;
use crate::screw::Isa;
use ::rerun::RecordingStream;

/// Samples per block entity.
const BLOCK: usize = 32;

/// ISAs whose point lies farther than this many robot lengths from the base are not drawn: near
/// rest (ω → 0) the axis runs off to infinity and would only stretch the view.
const REACH_ROBOT_LENGTHS: f64 = 1.5;

/// How far from the origin of {W} an ISA point may lie and still be drawn, m.
pub fn reach_m(robot: &Robot) -> f64 {
    REACH_ROBOT_LENGTHS * robot.total_length_m()
}

/// One segment's expected or sensed axode.
#[derive(Debug)]
pub struct AxodeTrail {
    path: String,
    colour: Rgba,
    block: usize,
    strips: Vec<[[f32; 3]; 2]>,
    colours: Vec<Rgba>,
}

impl AxodeTrail {
    fn new(path: String, colour: Rgba) -> Self {
        Self {
            path,
            colour,
            block: 0,
            strips: Vec::with_capacity(BLOCK),
            colours: Vec::with_capacity(BLOCK),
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

    /// Adds one ISA (expressed in the segment base frame `base`, given in {W}) as a line of
    /// half-length `half_m` along ω̂ through its point; faint when the gate was closed.
    pub fn push(
        &mut self,
        rec: &RecordingStream,
        base: &Iso3,
        isa: &Isa,
        half_m: f64,
        reach_m: f64,
        gate_open: bool,
    ) -> Result<(), RerunError> {
        let point = base * nalgebra::Point3::from(isa.point);
        let dir = base.rotation * isa.direction;
        if !(point.coords.norm() <= reach_m && dir.iter().all(|x| x.is_finite())) {
            return Ok(());
        }
        if self.strips.len() == BLOCK {
            self.block += 1;
            self.strips.clear();
            self.colours.clear();
        }
        let a = point.coords - dir * half_m;
        let b = point.coords + dir * half_m;
        self.strips.push([style::v3(&a), style::v3(&b)]);
        self.colours
            .push(if gate_open { self.colour } else { style::GATED });
        let lines = ::rerun::LineStrips3D::new(self.strips.iter().copied())
            .with_colors(self.colours.iter().copied())
            .with_radii([style::AXODE_RADIUS_M]);
        rec.log(format!("{}/b{:04}", self.path, self.block), &lines)
            .map_err(RerunError::log)
    }
}
