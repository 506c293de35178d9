//! The `[grid]` of a sweep spec: scene variations whose cartesian product is run, and how one
//! grid point changes a scenario (also what `axode run --set KEY=VALUE` applies).

use crate::scenario::Scenario;
use crate::sim::Compliance;

use super::SweepError;

/// A scene variation a grid can sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GridKey {
    /// `hit_segment`: the segment of the scene's first `hit` obstacle.
    HitSegment,
    /// `hit_disk`: its disk.
    HitDisk,
    /// `hit_at_s`: its instant, s.
    HitAtS,
    /// `speed`: the trajectory's speed scale (2 = twice as fast).
    Speed,
    /// `preset`: the tracker preset.
    Preset,
    /// `jitter_mm`: the tracker's white position noise, mm.
    JitterMm,
    /// `jitter_deg`: its white rotation noise, degrees.
    JitterDeg,
    /// `friction`: every obstacle's Coulomb friction coefficient.
    Friction,
    /// `compliance`: every obstacle's contact compliance (`"rigid"` or a table).
    Compliance,
}

/// One value of a grid axis.
#[derive(Debug, Clone, PartialEq)]
pub enum GridValue {
    Int(u64),
    Float(f64),
    Text(String),
    Compliance(Option<Compliance>),
}

/// One axis of the grid: a key and its values, in the order written.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    pub key: GridKey,
    pub values: Vec<GridValue>,
}

/// One point of the grid as applied to one scene: the keys that apply to it, each with a value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridPoint(pub Vec<(GridKey, GridValue)>);

impl GridKey {
    /// Every key, in the order columns are written.
    pub const ALL: [GridKey; 9] = [
        GridKey::HitSegment,
        GridKey::HitDisk,
        GridKey::HitAtS,
        GridKey::Speed,
        GridKey::Preset,
        GridKey::JitterMm,
        GridKey::JitterDeg,
        GridKey::Friction,
        GridKey::Compliance,
    ];

    /// The key as a spec writes it (`hit_disk`).
    pub fn name(self) -> &'static str {
        todo!()
    }

    pub fn parse(name: &str) -> Option<Self> {
        todo!()
    }

    /// Whether the key changes anything in `scenario` (the hit keys need a `hit` obstacle,
    /// friction and compliance an obstacle).
    pub fn applies_to(self, scenario: &Scenario) -> bool {
        todo!()
    }
}

impl GridValue {
    /// The value as a CSV cell and in labels (shortest round-trip decimal for floats).
    pub fn to_cell(&self) -> String {
        todo!()
    }
}

/// The grid points of `grid` for `scenario`: the cartesian product of the axes that apply to it
/// (first axis slowest), one empty point when none applies.
pub fn points_for(grid: &[GridAxis], scenario: &Scenario) -> Vec<GridPoint> {
    todo!()
}

impl GridPoint {
    /// `scenario` changed as the point says.
    ///
    /// # Errors
    /// [`SweepError::Grid`] for a value the scene cannot take.
    pub fn apply(&self, scenario: &Scenario) -> Result<Scenario, SweepError> {
        todo!()
    }

    /// A point from `KEY=VALUE` assignments (`axode run --set hit_disk=3`).
    pub fn parse_assignments(items: &[String]) -> Result<GridPoint, String> {
        todo!()
    }

    /// One cell per key of `keys`: this point's value, or `None` where it has none.
    pub fn cells(&self, keys: &[GridKey]) -> Vec<Option<String>> {
        todo!()
    }
}
