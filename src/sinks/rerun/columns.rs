//! High-rate streams sent as columns: the disks' and sensors' poses and the backbone, logged at
//! every physics step or tracker sample. One `log` call costs ~12 µs (serialization, a row
//! through the SDK's batcher): logged row by row, 21 disks at 100 Hz alone added 30 % to a
//! run's time and the whole recording 55 %. Buffered and sent with `send_columns` every
//! [`BATCH`] rows, the whole recording adds 24–30 % (docs/measurements.md); a viewer sees the
//! robot move at most 1 s of sim time late (a fraction of a second of wall time).

use super::style::{self, TIMELINE};
use super::RerunError;
use crate::math::Iso3;
use ::rerun::{LineStrips3D, RecordingStream, TimeColumn, Transform3D};

/// Rows per chunk.
const BATCH: usize = 100;

fn err(e: impl std::fmt::Display) -> RerunError {
    RerunError::log(e)
}

/// An entity's pose over time (its `Transform3D` translation and rotation).
#[derive(Debug)]
pub struct PoseTrack {
    path: String,
    times_s: Vec<f64>,
    translations: Vec<[f32; 3]>,
    rotations: Vec<::rerun::Quaternion>,
}

impl PoseTrack {
    pub fn new(path: String) -> Self {
        Self {
            path,
            times_s: Vec::with_capacity(BATCH),
            translations: Vec::with_capacity(BATCH),
            rotations: Vec::with_capacity(BATCH),
        }
    }

    pub fn push(&mut self, rec: &RecordingStream, t_s: f64, pose: &Iso3) -> Result<(), RerunError> {
        let (t, q) = style::pose_parts(pose);
        self.times_s.push(t_s);
        self.translations.push(t);
        self.rotations.push(q);
        if self.times_s.len() >= BATCH {
            self.flush(rec)?;
        }
        Ok(())
    }

    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.times_s.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_secs(TIMELINE, self.times_s.drain(..));
        let columns = Transform3D::update_fields()
            .with_many_translation(self.translations.drain(..))
            .with_many_quaternion(self.rotations.drain(..))
            .columns_of_unit_batches()
            .map_err(err)?;
        rec.send_columns(self.path.as_str(), [times], columns)
            .map_err(err)
    }
}

/// Line strips over time, a varying number per row (the backbone).
#[derive(Debug)]
pub struct StripTrack {
    path: String,
    times_s: Vec<f64>,
    strips: Vec<Vec<[f32; 3]>>,
    per_row: Vec<usize>,
}

impl StripTrack {
    pub fn new(path: String) -> Self {
        Self {
            path,
            times_s: Vec::with_capacity(BATCH),
            strips: Vec::new(),
            per_row: Vec::with_capacity(BATCH),
        }
    }

    pub fn push(
        &mut self,
        rec: &RecordingStream,
        t_s: f64,
        strips: impl IntoIterator<Item = Vec<[f32; 3]>>,
    ) -> Result<(), RerunError> {
        let before = self.strips.len();
        self.strips.extend(strips);
        self.per_row.push(self.strips.len() - before);
        self.times_s.push(t_s);
        if self.times_s.len() >= BATCH {
            self.flush(rec)?;
        }
        Ok(())
    }

    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.times_s.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_secs(TIMELINE, self.times_s.drain(..));
        let per_row: Vec<usize> = self.per_row.drain(..).collect();
        let columns = LineStrips3D::update_fields()
            .with_strips(self.strips.drain(..))
            .columns(per_row)
            .map_err(err)?;
        rec.send_columns(self.path.as_str(), [times], columns)
            .map_err(err)
    }
}

/// Every pose track by entity path, and the backbone.
#[derive(Debug, Default)]
pub struct Tracks {
    poses: std::collections::BTreeMap<String, PoseTrack>,
    backbone: Option<StripTrack>,
}

impl Tracks {
    /// The entity at `path` is at `pose` at `t_s`.
    pub fn pose(
        &mut self,
        rec: &RecordingStream,
        path: &str,
        t_s: f64,
        pose: &Iso3,
    ) -> Result<(), RerunError> {
        if !self.poses.contains_key(path) {
            self.poses
                .insert(path.to_string(), PoseTrack::new(path.to_string()));
        }
        match self.poses.get_mut(path) {
            Some(track) => track.push(rec, t_s, pose),
            None => Ok(()),
        }
    }

    /// The backbone is `strips` at `t_s`.
    pub fn backbone(
        &mut self,
        rec: &RecordingStream,
        t_s: f64,
        strips: impl IntoIterator<Item = Vec<[f32; 3]>>,
    ) -> Result<(), RerunError> {
        self.backbone
            .get_or_insert_with(|| StripTrack::new(super::layout::BACKBONE.to_string()))
            .push(rec, t_s, strips)
    }

    /// Sends everything buffered.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        for track in self.poses.values_mut() {
            track.flush(rec)?;
        }
        match &mut self.backbone {
            Some(b) => b.flush(rec),
            None => Ok(()),
        }
    }
}
