//! Errors of the virtual trackers.

/// Why a tracker could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensorError {
    /// A preset value (or a rate override) is out of its range; `field` names the
    /// [`TrackerPreset`](super::TrackerPreset) field (`metal.radius_m` for a field of the metal
    /// source).
    #[error("tracker preset `{preset}`: {field} = {value} is invalid: {reason}")]
    InvalidPreset {
        preset: String,
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
}
