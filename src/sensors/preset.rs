//! Tracker models: the figures that make one electromagnetic tracker differ from another.

use crate::math::Vec3;

use super::error::SensorError;

/// A source of electromagnetic distortion (a metal instrument, a table leg) that magnifies the
/// tracker's static distortion near it.
///
/// At distance d from `position_m` the distortion field is multiplied by
/// `1 + (strength − 1) / (1 + (d / radius_m)³)`: `strength` right at the source, 1 far away.
/// It scales the existing field; with zero accuracy figures a metal source has no effect.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetalSource {
    /// Position of the source in the tracker (world) frame, m.
    pub position_m: Vec3,
    /// Multiplier of the distortion at the source (≥ 0; > 1 makes it worse).
    pub strength: f64,
    /// Distance at which the extra distortion has fallen to half, m (> 0).
    pub radius_m: f64,
}

/// A built-in preset's constructor.
type MakePreset = fn() -> TrackerPreset;

/// The figures of one tracker model, SI units. Every standard deviation and RMS is per
/// sensor, in the tracker (world) frame.
///
/// Position figures are of the error vector: `jitter_position_m` is the standard deviation
/// *per axis*, `accuracy_position_m` the RMS of the *norm* of the static error vector over the
/// workspace (the way manufacturers quote "RMS accuracy"); the rotation figures likewise, for
/// rotation vectors.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackerPreset {
    /// Short name (`trakstar`, `aurora`, `ideal`, or the user's).
    pub name: String,
    /// Measurement rate of the whole system, Hz (> 0): all sensors of one tracker are sampled
    /// together.
    pub rate_hz: f64,
    /// Standard deviation of the white position noise, per axis, m (≥ 0).
    pub jitter_position_m: f64,
    /// Standard deviation of the white rotation noise, per axis of a rotation vector applied in
    /// the tracker frame, rad (≥ 0).
    pub jitter_rotation_rad: f64,
    /// RMS over the workspace of the norm of the static, smooth, position-dependent position
    /// error, m (≥ 0).
    pub accuracy_position_m: f64,
    /// RMS over the workspace of the norm of the static rotation error (a rotation vector), rad
    /// (≥ 0).
    pub accuracy_rotation_rad: f64,
    /// Spatial correlation length of the distortion field, m (> 0).
    pub distortion_length_m: f64,
    /// Position resolution of the reported values (each coordinate snaps to a multiple), m;
    /// 0 = none.
    pub quantization_position_m: f64,
    /// Rotation resolution (each component of the reported rotation vector snaps to a
    /// multiple), rad; 0 = none.
    pub quantization_rotation_rad: f64,
    /// Delay from acquisition to delivery, s (≥ 0).
    pub latency_s: f64,
    /// Probability that one sensor's sample is lost, independently per sensor and sample,
    /// in [0, 1].
    pub dropout_probability: f64,
    /// An optional distorter in the field.
    pub metal: Option<MetalSource>,
    /// Standard deviation, per axis, of the noise of the tracker's distortion indicator, m
    /// (≥ 0): what the indicator reads where nothing distorts the field is the norm of that
    /// noise (docs/design.md, "The distortion indicator").
    #[serde(default)]
    pub indicator_noise_m: f64,
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The fastest tracker a scene may ask for, Hz: EM trackers sample at 40–420 Hz, and beyond the
/// physics' 1/dt_s the samples repeat poses (each sample is kept, so memory grows with it).
pub const MAX_RATE_HZ: f64 = 1000.0;

impl TrackerPreset {
    /// Ascension (NDI) 3D Guidance trakSTAR with a Model 130 sensor.
    ///
    /// - 80 Hz: the trakSTAR's default measurement rate (also the rate `bajo2012.toml` uses).
    /// - Accuracy 1.4 mm / 0.5° RMS: Ascension's 3D Guidance specification for the Model 130
    ///   sensor (the figure Bajo & Simaan's setup and `scenes/robots/bajo2012.toml` quote).
    /// - Jitter 0.1 mm / 0.05° per axis: within the 0.08–0.3 mm of real EM jitter that
    ///   docs/design.md collects (Ascension microBIRD 0.08 mm), and the data point docs/design.md reports
    ///   for the paper's robot at 80 Hz.
    /// - Chosen, not published: latency 10 ms, correlation length of the distortion 0.1 m, no
    ///   quantization (the API reports doubles), no dropouts.
    /// - The distortion indicator: the trakSTAR's per-sensor "quality" number (3D Guidance
    ///   API's `*_Q` records), read as an equivalent error in metres with a noise of the
    ///   position jitter's size (chosen: Ascension publishes no figure).
    pub fn trakstar() -> Self {
        TrackerPreset {
            name: "trakstar".into(),
            rate_hz: 80.0,
            jitter_position_m: 0.1e-3,
            jitter_rotation_rad: 0.05 * DEG,
            accuracy_position_m: 1.4e-3,
            accuracy_rotation_rad: 0.5 * DEG,
            distortion_length_m: 0.1,
            quantization_position_m: 0.0,
            quantization_rotation_rad: 0.0,
            latency_s: 0.01,
            dropout_probability: 0.0,
            metal: None,
            indicator_noise_m: 0.1e-3,
        }
    }

    /// NDI Aurora with a 6-DOF sensor.
    ///
    /// - 40 Hz: the Aurora's update rate.
    /// - Accuracy 0.9 mm / 0.3° RMS: NDI's Aurora specification for 6-DOF sensors.
    /// - Jitter 0.2 mm / 0.1° per axis: within the 0.14–0.33 mm of Aurora jitter that
    ///   docs/design.md collects.
    /// - Chosen, not published: latency 25 ms (one frame), correlation length of the
    ///   distortion 0.1 m, no quantization, no dropouts.
    /// - The distortion indicator: the Aurora's per-tool "indicator value" (the RMS misfit of
    ///   the tool's coils to the field model), with a noise of the jitter's size (chosen).
    pub fn aurora() -> Self {
        TrackerPreset {
            name: "aurora".into(),
            rate_hz: 40.0,
            jitter_position_m: 0.2e-3,
            jitter_rotation_rad: 0.1 * DEG,
            accuracy_position_m: 0.9e-3,
            accuracy_rotation_rad: 0.3 * DEG,
            distortion_length_m: 0.1,
            quantization_position_m: 0.0,
            quantization_rotation_rad: 0.0,
            latency_s: 0.025,
            dropout_probability: 0.0,
            metal: None,
            indicator_noise_m: 0.2e-3,
        }
    }

    /// A perfect tracker at 80 Hz: no noise, no distortion, no delay, no loss. Its samples are
    /// the true sensor poses exactly.
    pub fn ideal() -> Self {
        TrackerPreset {
            name: "ideal".into(),
            rate_hz: 80.0,
            jitter_position_m: 0.0,
            jitter_rotation_rad: 0.0,
            accuracy_position_m: 0.0,
            accuracy_rotation_rad: 0.0,
            distortion_length_m: 0.1,
            quantization_position_m: 0.0,
            quantization_rotation_rad: 0.0,
            latency_s: 0.0,
            dropout_probability: 0.0,
            metal: None,
            indicator_noise_m: 0.0,
        }
    }

    /// The built-in presets by name: the one list every other place reads.
    const BUILT_IN: [(&'static str, MakePreset); 3] = [
        ("trakstar", Self::trakstar),
        ("aurora", Self::aurora),
        ("ideal", Self::ideal),
    ];

    /// The names [`TrackerPreset::by_name`] knows.
    pub fn names() -> [&'static str; 3] {
        Self::BUILT_IN.map(|(name, _)| name)
    }

    /// The built-in preset of that name (ASCII case and surrounding blanks ignored), or `None`.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::named(name).map(|(_, preset)| preset)
    }

    /// [`TrackerPreset::by_name`] with the name as [`TrackerPreset::names`] spells it.
    pub fn named(name: &str) -> Option<(&'static str, Self)> {
        let name = name.trim();
        Self::BUILT_IN
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(n, make)| (*n, make()))
    }

    /// Checks every value against the range documented on its field.
    ///
    /// # Errors
    /// [`SensorError::InvalidPreset`] naming the first offending field.
    pub fn validate(&self) -> Result<(), SensorError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(SensorError::InvalidPreset {
                preset: self.name.clone(),
                field,
                value,
                reason,
            })
        };
        let positive = [
            ("rate_hz", self.rate_hz),
            ("distortion_length_m", self.distortion_length_m),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v, "must be finite and > 0");
            }
        }
        if self.rate_hz > MAX_RATE_HZ {
            return bad(
                "rate_hz",
                self.rate_hz,
                "must be at most 1000 Hz (EM trackers sample at 40-420 Hz; the physics steps every 10 ms by default)",
            );
        }
        let non_negative = [
            ("jitter_position_m", self.jitter_position_m),
            ("jitter_rotation_rad", self.jitter_rotation_rad),
            ("accuracy_position_m", self.accuracy_position_m),
            ("accuracy_rotation_rad", self.accuracy_rotation_rad),
            ("quantization_position_m", self.quantization_position_m),
            ("quantization_rotation_rad", self.quantization_rotation_rad),
            ("latency_s", self.latency_s),
            ("indicator_noise_m", self.indicator_noise_m),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "must be finite and ≥ 0");
            }
        }
        let p = self.dropout_probability;
        if !(0.0..=1.0).contains(&p) {
            return bad("dropout_probability", p, "must be in [0, 1]");
        }
        if let Some(m) = &self.metal {
            if let Some(v) = m.position_m.iter().find(|v| !v.is_finite()) {
                return bad("metal.position_m", *v, "must be finite");
            }
            if !(m.strength.is_finite() && m.strength >= 0.0) {
                return bad("metal.strength", m.strength, "must be finite and ≥ 0");
            }
            if !(m.radius_m.is_finite() && m.radius_m > 0.0) {
                return bad("metal.radius_m", m.radius_m, "must be finite and > 0");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_preset_is_valid_and_found() {
        for name in TrackerPreset::names() {
            let p = TrackerPreset::by_name(name).unwrap();
            assert_eq!(p.name, *name);
            p.validate().unwrap();
        }
        assert_eq!(
            TrackerPreset::by_name("TrakSTAR"),
            Some(TrackerPreset::trakstar())
        );
        assert_eq!(TrackerPreset::by_name("polaris"), None);
    }

    #[test]
    fn invalid_values_are_named() {
        let mut p = TrackerPreset::trakstar();
        p.dropout_probability = 1.5;
        let e = p.validate().unwrap_err();
        assert!(matches!(
            e,
            SensorError::InvalidPreset {
                field: "dropout_probability",
                ..
            }
        ));
        let mut p = TrackerPreset::aurora();
        p.jitter_position_m = f64::NAN;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("jitter_position_m"));
        let mut p = TrackerPreset::ideal();
        p.metal = Some(MetalSource {
            position_m: Vec3::zeros(),
            strength: 3.0,
            radius_m: 0.0,
        });
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("metal.radius_m"));
        let mut p = TrackerPreset::ideal();
        p.rate_hz = 0.0;
        assert!(p.validate().unwrap_err().to_string().contains("rate_hz"));
        // Every sample is kept: a gigahertz tracker filled 2 GB in seconds.
        p.rate_hz = 1e9;
        assert!(p.validate().unwrap_err().to_string().contains("1000 Hz"));
        p.rate_hz = MAX_RATE_HZ;
        assert!(p.validate().is_ok());
    }
}
