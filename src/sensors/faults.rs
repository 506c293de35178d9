//! Faults real electromagnetic trackers show, injected into a tracker's samples: a burst of
//! dropouts, a metal object brought near (a distortion that grows), a sensor reseated mid-run
//! (a position and rotation jump that stays), a sensor creeping in its holder (an offset that
//! grows, then stays), and invalid samples (NaN, far out of the
//! tracker's range, a quaternion off the unit sphere).
//!
//! What a fault does not say (its sensor, its start, its length, its direction) is drawn from
//! one ChaCha8 generator seeded with [`fault_seed`]`(seed)`, six draws per fault in the scene's
//! order whether or not they are used, so that naming one field never moves another's draw and
//! the tracker's own noise is untouched. The pipeline never sees this module: it must tell a
//! fault from a contact on the samples alone (`pipeline::SensorGuard`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::math::{Iso3, Quat, Vec3};

use super::TrackerSample;

/// A fault's class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// Every sample of the sensor lost for a while.
    DropoutBurst,
    /// A metal object near one sensor: a distortion of every sensor near it, growing from none
    /// to its peak over the fault's duration, then staying.
    Metal,
    /// The sensor reseated in its mount: its pose jumps once and keeps the offset.
    Jump,
    /// NaN positions for a while.
    Nan,
    /// Positions far outside any tracker's volume for a while.
    OutOfRange,
    /// Quaternions of norm 1.5 for a while.
    NonUnit,
    /// The sensor's last pose before the fault repeated for a while, to the bit: a stalled
    /// driver or a tracker that re-sends its last reading.
    Frozen,
    /// The sensor creeping in its holder: its position moves off its disk at a steady rate
    /// over the fault's duration to its size, then stays. The field is not distorted, so the
    /// tracker's indicator and the other sensors see nothing of it.
    Creep,
}

impl FaultKind {
    pub const ALL: [FaultKind; 8] = [
        FaultKind::DropoutBurst,
        FaultKind::Metal,
        FaultKind::Jump,
        FaultKind::Nan,
        FaultKind::OutOfRange,
        FaultKind::NonUnit,
        FaultKind::Frozen,
        FaultKind::Creep,
    ];

    /// The name a scene writes (`dropout-burst`).
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::DropoutBurst => "dropout-burst",
            FaultKind::Metal => "metal",
            FaultKind::Jump => "jump",
            FaultKind::Nan => "nan",
            FaultKind::OutOfRange => "out-of-range",
            FaultKind::NonUnit => "non-unit",
            FaultKind::Frozen => "frozen",
            FaultKind::Creep => "creep",
        }
    }

    /// Whether the class has a size (`magnitude_mm`, `magnitude_deg`): a jump, a metal object
    /// and a creep.
    pub fn is_sized(self) -> bool {
        matches!(self, FaultKind::Jump | FaultKind::Metal | FaultKind::Creep)
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The range a drawn duration comes from, s: bursts and freezes of 0.1–2 s (the issue's),
    /// invalid stretches of 0.05–0.5 s, a metal object brought near and a sensor creeping over
    /// 1–3 s; a jump has none.
    fn duration_range_s(self) -> (f64, f64) {
        match self {
            FaultKind::DropoutBurst | FaultKind::Frozen => (0.1, 2.0),
            FaultKind::Metal | FaultKind::Creep => (1.0, 3.0),
            FaultKind::Jump => (0.0, 0.0),
            FaultKind::Nan | FaultKind::OutOfRange | FaultKind::NonUnit => (0.05, 0.5),
        }
    }

    /// The default size: a reseated sensor moves 5 mm and turns 3°; a metal object distorts by
    /// up to 10 mm and 3° at its centre (EM distortion near steel reaches centimetres); a
    /// creeping sensor slides 5 mm in its holder without turning (chosen: a sensor coil glued or
    /// clamped in a bore slides along it before it turns).
    fn default_magnitude(self) -> (f64, f64) {
        match self {
            FaultKind::Jump => (5.0, 3.0),
            FaultKind::Creep => (5.0, 0.0),
            FaultKind::Metal => (10.0, 3.0),
            _ => (0.0, 0.0),
        }
    }
}

/// One fault as a scene writes it (`[[sensors.fault]]`); `None` fields are drawn.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FaultSpec {
    pub kind: FaultKind,
    /// The sensor id it strikes (for `metal`, the one it is brought near).
    pub sensor: Option<usize>,
    /// When it starts, scenario time, s (drawn in 10–90 % of the run).
    pub start_s: Option<f64>,
    /// How long it lasts (bursts and invalid samples) or grows (metal, creep), s.
    pub duration_s: Option<f64>,
    /// Position size, mm: the jump, the metal's peak distortion, or the creep's slide.
    pub magnitude_mm: Option<f64>,
    /// Rotation size, degrees: the jump's, the metal's peak, or the creep's turn.
    pub magnitude_deg: Option<f64>,
}

impl FaultSpec {
    /// A fault of `kind` with everything drawn.
    pub fn drawn(kind: FaultKind) -> Self {
        Self {
            kind,
            sensor: None,
            start_s: None,
            duration_s: None,
            magnitude_mm: None,
            magnitude_deg: None,
        }
    }
}

/// Radius of a metal object's influence, m: its distortion falls to 61 % at this distance
/// (a Gaussian bump), so a segment's two sensors, tens of mm apart, see different distortions.
const METAL_RADIUS_M: f64 = 0.05;

/// The range of a metal object's effect on the tracker's distortion indicator: the indicator
/// reads this fraction of the position error the object causes at a sensor, drawn per fault
/// (chosen: an indicator sees the field's misfit to its model, which depends on the metal's
/// kind and shape, so part of a distortion can be invisible to it; docs/design.md).
const METAL_INDICATOR_GAIN: (f64, f64) = (0.25, 1.0);

/// Where an out-of-range sample is put, m from the tracker's origin: beyond any EM tracker's
/// volume (the largest measure within about 1.5 m).
const OUT_OF_RANGE_M: f64 = 10.0;

/// One fault with every field resolved: what was injected, for the results.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InjectedFault {
    pub kind: FaultKind,
    pub sensor: usize,
    pub start_s: f64,
    /// Its end, s (a jump and a metal object stay: `None`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// Ramp of a metal object or a creep, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnitude_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnitude_deg: Option<f64>,
    /// A metal object's gain on the distortion indicator (what fraction of its position error
    /// the indicator reads).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub indicator_gain: Option<f64>,
    /// Unit direction of the position error (tracker frame).
    #[serde(skip)]
    direction: Vec3,
    /// Unit axis of the rotation error (tracker frame).
    #[serde(skip)]
    axis: Vec3,
    /// A metal object's centre: the struck sensor's true position when it is brought near.
    #[serde(skip)]
    centre_m: Option<Vec3>,
    /// A frozen sensor's pose: its reading at the fault's first sample (`Some(None)`: it had
    /// none, and stays silent).
    #[serde(skip)]
    held: Option<Option<Iso3>>,
}

/// The seed of a scenario's fault generator.
pub fn fault_seed(seed: u64) -> u64 {
    seed ^ 0xFA17_5EED_0BAD_C0DE
}

/// The faults of one trial, applied to its samples in time order.
#[derive(Debug, Clone, Default)]
pub struct FaultInjector {
    faults: Vec<InjectedFault>,
}

impl FaultInjector {
    /// Resolves `specs` for a trial of `duration_s` with `seed`, on the sensors `mounted`
    /// (a drawn sensor is one of them; none mounted: no fault can strike).
    pub fn new(specs: &[FaultSpec], seed: u64, duration_s: f64, mounted: &[usize]) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(fault_seed(seed));
        // The indicator gains from a generator of their own: the six draws of every fault
        // stay what they were before the indicator was modelled.
        let mut gain_rng = ChaCha8Rng::seed_from_u64(fault_seed(seed) ^ 0x6A1_17D1_CA70);
        let mut faults = Vec::new();
        for spec in specs {
            let u_gain: f64 = gain_rng.random();
            let u_sensor: f64 = rng.random();
            let u_start: f64 = rng.random();
            let u_duration: f64 = rng.random();
            let direction = unit(&mut rng);
            let axis = unit(&mut rng);
            if mounted.is_empty() {
                continue;
            }
            let drawn_sensor =
                mounted[((u_sensor * mounted.len() as f64) as usize).min(mounted.len() - 1)];
            let kind = spec.kind;
            let start_s = spec.start_s.unwrap_or((0.1 + 0.8 * u_start) * duration_s);
            let (lo, hi) = kind.duration_range_s();
            let length_s = spec.duration_s.unwrap_or(lo + (hi - lo) * u_duration);
            let (mm, deg) = kind.default_magnitude();
            let sized = kind.is_sized();
            faults.push(InjectedFault {
                kind,
                sensor: spec.sensor.unwrap_or(drawn_sensor),
                start_s,
                end_s: match kind {
                    FaultKind::Jump | FaultKind::Metal | FaultKind::Creep => None,
                    _ => Some(start_s + length_s),
                },
                ramp_s: matches!(kind, FaultKind::Metal | FaultKind::Creep).then_some(length_s),
                magnitude_mm: sized.then(|| spec.magnitude_mm.unwrap_or(mm)),
                magnitude_deg: sized.then(|| spec.magnitude_deg.unwrap_or(deg)),
                indicator_gain: (kind == FaultKind::Metal).then(|| {
                    let (lo, hi) = METAL_INDICATOR_GAIN;
                    lo + (hi - lo) * u_gain
                }),
                direction,
                axis,
                centre_m: None,
                held: None,
            });
        }
        Self { faults }
    }

    /// The faults as resolved.
    pub fn faults(&self) -> &[InjectedFault] {
        &self.faults
    }

    /// Applies every fault active at the sample's instant to its measured poses (its truth is
    /// left alone).
    pub fn apply(&mut self, sample: &mut TrackerSample) {
        let t = sample.t_s;
        for f in &mut self.faults {
            if t < f.start_s || f.end_s.is_some_and(|end| t >= end) {
                continue;
            }
            let id = f.sensor;
            match f.kind {
                FaultKind::DropoutBurst => {
                    set(sample, id, None);
                    if let Some(q) = sample.indicators.get_mut(id) {
                        *q = None;
                    }
                }
                FaultKind::Nan => map(sample, id, |p| {
                    p.translation.vector = Vec3::repeat(f64::NAN);
                }),
                FaultKind::OutOfRange => map(sample, id, |p| {
                    p.translation.vector = f.direction * OUT_OF_RANGE_M;
                }),
                FaultKind::NonUnit => map(sample, id, |p| {
                    p.rotation = Quat::new_unchecked(p.rotation.into_inner() * 1.5);
                }),
                FaultKind::Frozen => {
                    let now = sample.poses.get(id).copied().flatten();
                    let held = *f.held.get_or_insert(now);
                    set(sample, id, held);
                }
                FaultKind::Jump => {
                    let dp = f.direction * f.magnitude_mm.unwrap_or(0.0) * 1e-3;
                    let dr = f.axis * f.magnitude_deg.unwrap_or(0.0).to_radians();
                    map(sample, id, |p| shift(p, dp, dr, 1.0));
                }
                FaultKind::Creep => {
                    // It slides in its holder, so its offset is fixed in its own frame (the
                    // disk's), not in the tracker's.
                    let grown = ((t - f.start_s) / f.ramp_s.unwrap_or(0.0)).clamp(0.0, 1.0);
                    let dp = f.direction * f.magnitude_mm.unwrap_or(0.0) * 1e-3 * grown;
                    let dr = f.axis * f.magnitude_deg.unwrap_or(0.0).to_radians() * grown;
                    map(sample, id, |p| {
                        p.translation.vector += p.rotation * dp;
                        p.rotation *= Quat::from_scaled_axis(dr);
                    });
                }
                FaultKind::Metal => {
                    if f.centre_m.is_none() {
                        f.centre_m = sample
                            .truth
                            .get(id)
                            .copied()
                            .flatten()
                            .map(|p| p.translation.vector);
                    }
                    let Some(centre) = f.centre_m else { continue };
                    let grown = ((t - f.start_s) / f.ramp_s.unwrap_or(0.0)).clamp(0.0, 1.0);
                    let dp = f.direction * f.magnitude_mm.unwrap_or(0.0) * 1e-3;
                    let dr = f.axis * f.magnitude_deg.unwrap_or(0.0).to_radians();
                    for s in 0..sample.poses.len() {
                        let Some(truth) = sample.truth.get(s).copied().flatten() else {
                            continue;
                        };
                        let d2 = (truth.translation.vector - centre).norm_squared();
                        let w = grown * (-0.5 * d2 / (METAL_RADIUS_M * METAL_RADIUS_M)).exp();
                        map(sample, s, |p| shift(p, dp, dr, w));
                        // The indicator reads part of the error it causes (its noise is the
                        // tracker's, already in the reading).
                        if let Some(Some(q)) = sample.indicators.get_mut(s) {
                            *q += f.indicator_gain.unwrap_or(0.0) * w * dp.norm();
                        }
                    }
                }
            }
        }
    }
}

/// A uniformly distributed unit vector.
fn unit(rng: &mut ChaCha8Rng) -> Vec3 {
    let v: Vec3 = Vec3::from_fn(|_, _| StandardNormal.sample(rng));
    let n = v.norm();
    if n > 1e-12 {
        v / n
    } else {
        Vec3::x()
    }
}

fn set(sample: &mut TrackerSample, id: usize, pose: Option<Iso3>) {
    if let Some(slot) = sample.poses.get_mut(id) {
        *slot = pose;
    }
}

fn map(sample: &mut TrackerSample, id: usize, f: impl FnOnce(&mut Iso3)) {
    if let Some(Some(p)) = sample.poses.get_mut(id) {
        f(p);
    }
}

/// Moves `p` by `w·dp` and turns it by `w·dr` (a rotation vector, tracker frame).
fn shift(p: &mut Iso3, dp: Vec3, dr: Vec3, w: f64) {
    p.translation.vector += dp * w;
    p.rotation = Quat::from_scaled_axis(dr * w) * p.rotation;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t_s: f64, n: usize) -> TrackerSample {
        let poses: Vec<Option<Iso3>> = (0..n)
            .map(|i| Some(Iso3::translation(0.0, 0.0, 0.03 * i as f64)))
            .collect();
        TrackerSample {
            t_s,
            delivered_s: t_s,
            truth: poses.clone(),
            indicators: vec![Some(0.0); n],
            poses,
        }
    }

    fn spec(kind: FaultKind) -> FaultSpec {
        FaultSpec {
            sensor: Some(2),
            start_s: Some(1.0),
            duration_s: Some(0.5),
            ..FaultSpec::drawn(kind)
        }
    }

    #[test]
    fn a_burst_drops_only_its_sensor_and_only_while_it_lasts() {
        let mut f = FaultInjector::new(&[spec(FaultKind::DropoutBurst)], 1, 5.0, &[0, 1, 2, 3]);
        for (t, dropped) in [(0.99, false), (1.0, true), (1.49, true), (1.5, false)] {
            let mut s = sample(t, 4);
            f.apply(&mut s);
            assert_eq!(s.poses[2].is_none(), dropped, "t = {t}");
            assert!(s.poses[1].is_some() && s.poses[3].is_some());
        }
    }

    #[test]
    fn a_frozen_sensor_repeats_its_first_reading_to_the_bit_while_it_lasts() {
        let mut f = FaultInjector::new(&[spec(FaultKind::Frozen)], 1, 5.0, &[0, 1, 2, 3]);
        let moving = |t: f64| {
            let mut s = sample(t, 4);
            for p in s.poses.iter_mut().flatten() {
                p.translation.vector.x = t;
            }
            s
        };
        let mut first = None;
        for t in [0.99, 1.0, 1.2, 1.49, 1.5] {
            let mut s = moving(t);
            f.apply(&mut s);
            let got = s.poses[2].unwrap();
            match t {
                0.99 | 1.5 => assert_eq!(got.translation.vector.x, t, "t = {t}"),
                _ => assert_eq!(got, *first.get_or_insert(got), "t = {t}"),
            }
            assert_eq!(s.poses[1].unwrap().translation.vector.x, t);
        }
        assert_eq!(first.unwrap().translation.vector.x, 1.0);
    }

    #[test]
    fn a_jump_stays_with_its_size() {
        let mut f = FaultInjector::new(&[spec(FaultKind::Jump)], 7, 5.0, &[0, 1, 2, 3]);
        for t in [1.0, 3.0] {
            let mut s = sample(t, 4);
            f.apply(&mut s);
            let (p, q) = (s.poses[2].unwrap(), s.truth[2].unwrap());
            let moved_mm = (p.translation.vector - q.translation.vector).norm() * 1e3;
            assert!((moved_mm - 5.0).abs() < 1e-9, "{moved_mm}");
            assert!((p.rotation.angle_to(&q.rotation).to_degrees() - 3.0).abs() < 1e-9);
        }
    }

    #[test]
    fn metal_grows_to_its_peak_and_fades_with_distance() {
        let mut f = FaultInjector::new(&[spec(FaultKind::Metal)], 3, 5.0, &[0, 1, 2, 3]);
        let err = |f: &mut FaultInjector, t: f64, id: usize| {
            let mut s = sample(t, 4);
            f.apply(&mut s);
            (s.poses[id].unwrap().translation.vector - s.truth[id].unwrap().translation.vector)
                .norm()
                * 1e3
        };
        assert!(
            (err(&mut f, 1.25, 2) - 5.0).abs() < 1e-9,
            "half grown at the centre"
        );
        assert!(
            (err(&mut f, 2.0, 2) - 10.0).abs() < 1e-9,
            "full at the centre"
        );
        // Sensor 3 is 30 mm away: exp(−0.5 · 0.36) of the peak.
        let expected = 10.0 * (-0.5f64 * 0.36).exp();
        assert!((err(&mut f, 2.0, 3) - expected).abs() < 1e-9);
    }

    #[test]
    fn the_indicator_reads_its_gain_times_the_metal_s_error_and_drops_with_a_burst() {
        let mut f = FaultInjector::new(&[spec(FaultKind::Metal)], 3, 5.0, &[0, 1, 2, 3]);
        let gain = f.faults()[0]
            .indicator_gain
            .expect("a metal fault has a gain");
        let (lo, hi) = METAL_INDICATOR_GAIN;
        assert!((lo..=hi).contains(&gain));
        for (t, id) in [(0.5, 2), (1.25, 2), (2.0, 2), (2.0, 3), (2.0, 0)] {
            let mut s = sample(t, 4);
            f.apply(&mut s);
            let error_m = (s.poses[id].unwrap().translation.vector
                - s.truth[id].unwrap().translation.vector)
                .norm();
            let q = s.indicators[id].expect("a measured sensor has an indicator");
            assert!((q - gain * error_m).abs() < 1e-15, "t = {t}, sensor {id}");
        }
        // Another seed, another gain; a jump does not touch the indicator.
        let other = FaultInjector::new(&[spec(FaultKind::Metal)], 4, 5.0, &[0, 1, 2, 3]);
        assert_ne!(other.faults()[0].indicator_gain, Some(gain));
        let mut jump = FaultInjector::new(&[spec(FaultKind::Jump)], 3, 5.0, &[0, 1, 2, 3]);
        assert_eq!(jump.faults()[0].indicator_gain, None);
        let mut s = sample(2.0, 4);
        jump.apply(&mut s);
        assert_eq!(s.indicators, vec![Some(0.0); 4]);
        let mut burst = FaultInjector::new(&[spec(FaultKind::DropoutBurst)], 3, 5.0, &[0, 1, 2, 3]);
        let mut s = sample(1.2, 4);
        burst.apply(&mut s);
        assert_eq!(s.indicators[2], None);
    }

    #[test]
    fn invalid_samples_are_invalid() {
        let mut f = FaultInjector::new(
            &[
                spec(FaultKind::Nan),
                FaultSpec {
                    sensor: Some(1),
                    ..spec(FaultKind::NonUnit)
                },
                FaultSpec {
                    sensor: Some(3),
                    ..spec(FaultKind::OutOfRange)
                },
            ],
            1,
            5.0,
            &[0, 1, 2, 3],
        );
        let mut s = sample(1.2, 4);
        f.apply(&mut s);
        assert!(s.poses[2].unwrap().translation.vector.x.is_nan());
        assert!((s.poses[1].unwrap().rotation.into_inner().norm() - 1.5).abs() < 1e-12);
        assert!((s.poses[3].unwrap().translation.vector.norm() - OUT_OF_RANGE_M).abs() < 1e-9);
    }

    #[test]
    fn drawn_fields_are_seeded_and_independent_of_named_ones() {
        let drawn = |seed, spec: FaultSpec| {
            FaultInjector::new(
                &[spec, FaultSpec::drawn(FaultKind::DropoutBurst)],
                seed,
                10.0,
                &[0, 1, 2, 3],
            )
            .faults()[1]
                .clone()
        };
        let a = drawn(5, FaultSpec::drawn(FaultKind::Jump));
        let b = drawn(5, spec(FaultKind::Jump));
        assert_eq!(
            a, b,
            "naming the first fault's fields moves no draw of the second"
        );
        assert_ne!(a, drawn(6, FaultSpec::drawn(FaultKind::Jump)));
        assert!((1.0..=9.0).contains(&a.start_s));
        let length = a.end_s.unwrap() - a.start_s;
        assert!((0.1..=2.0).contains(&length));
    }
}
