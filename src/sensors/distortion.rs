//! The static distortion of an electromagnetic tracker: a smooth, deterministic function of
//! the sensor's position, the same error at the same place every time.
//!
//! Each of the position and rotation errors is a sum of [`DISTORTION_FEATURES`] random Fourier
//! features `Σ a_i cos(k_i · x + φ_i)` with vector amplitudes a_i ~ N(0, I), wave vectors
//! k_i ~ N(0, I / ℓ²) (the spectrum of a Gaussian kernel of correlation length ℓ =
//! `distortion_length_m`) and phases φ_i ~ U(0, 2π), all drawn from a ChaCha8 generator seeded
//! from the scenario seed and the label `"distortion"`. The sum is then scaled so that the RMS
//! of its norm over the [`Workspace`] (a 16³ grid of cell centres) equals the accuracy figure
//! exactly. The position features are drawn first, the rotation features next, both always, so
//! changing one accuracy figure never changes the other field.
//!
//! The rotation error is a rotation vector applied in the tracker frame: R_meas = exp(r(p))·R.
//! It depends on the position only, not on the sensor's orientation (a simplification).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::math::{Iso3, Quat, Vec3};

use super::preset::{MetalSource, TrackerPreset};

/// Number of random Fourier features per field.
pub const DISTORTION_FEATURES: usize = 16;

/// Points per axis of the grid the RMS is normalized on.
const GRID: usize = 16;

/// The cube over which the distortion's RMS equals the preset's accuracy figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Centre of the cube in the tracker (world) frame, m.
    pub center: Vec3,
    /// Half the side of the cube, m (> 0).
    pub half_extent_m: f64,
}

impl Workspace {
    /// A cube centred on `center` with sides `2·half_extent_m`.
    pub fn cube(center: Vec3, half_extent_m: f64) -> Self {
        Workspace {
            center,
            half_extent_m,
        }
    }

    /// Where a robot can reach: the cube centred on its base (the world origin, docs/design.md) with
    /// half-side the robot's total length (at least 1 cm).
    pub fn for_robot(robot: &crate::robot::Robot) -> Self {
        Workspace::cube(Vec3::zeros(), robot.total_length_m().max(0.01))
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Features {
    wave: Vec<Vec3>,
    phase: Vec<f64>,
    amplitude: Vec<Vec3>,
}

impl Features {
    fn draw(rng: &mut ChaCha8Rng, length_m: f64) -> Self {
        let mut wave = Vec::with_capacity(DISTORTION_FEATURES);
        let mut phase = Vec::with_capacity(DISTORTION_FEATURES);
        let mut amplitude = Vec::with_capacity(DISTORTION_FEATURES);
        for _ in 0..DISTORTION_FEATURES {
            let k: Vec3 = Vec3::from_fn(|_, _| StandardNormal.sample(rng));
            wave.push(k / length_m);
            phase.push(rng.random::<f64>() * std::f64::consts::TAU);
            amplitude.push(Vec3::from_fn(|_, _| StandardNormal.sample(rng)));
        }
        Features {
            wave,
            phase,
            amplitude,
        }
    }

    fn eval(&self, p: &Vec3) -> Vec3 {
        let mut out = Vec3::zeros();
        for ((k, phi), a) in self.wave.iter().zip(&self.phase).zip(&self.amplitude) {
            out += a * (k.dot(p) + phi).cos();
        }
        out
    }

    /// Scales the amplitudes so that the RMS of the norm over `ws` is `rms`; `None` if the
    /// target is zero (the field is then exactly zero).
    fn normalized(mut self, rms: f64, ws: &Workspace) -> Option<Self> {
        if rms == 0.0 {
            return None;
        }
        let mut sum = 0.0;
        for i in 0..GRID {
            for j in 0..GRID {
                for l in 0..GRID {
                    let u = |n: usize| (n as f64 + 0.5) / GRID as f64 * 2.0 - 1.0;
                    let p = ws.center + Vec3::new(u(i), u(j), u(l)) * ws.half_extent_m;
                    sum += self.eval(&p).norm_squared();
                }
            }
        }
        let current = (sum / (GRID * GRID * GRID) as f64).sqrt();
        if !(current.is_finite() && current > 0.0) {
            return None;
        }
        let scale = rms / current;
        for a in &mut self.amplitude {
            *a *= scale;
        }
        Some(self)
    }
}

/// The static position and rotation error of a tracker as a function of position.
#[derive(Debug, Clone, PartialEq)]
pub struct DistortionField {
    position: Option<Features>,
    rotation: Option<Features>,
    metal: Option<MetalSource>,
}

impl DistortionField {
    /// The field of `preset` (its accuracy figures, correlation length and metal source) for
    /// the scenario `seed`, normalized over `workspace`. The preset is assumed valid
    /// ([`TrackerPreset::validate`]); a non-positive workspace falls back to a 0.1 m cube.
    pub fn new(preset: &TrackerPreset, seed: u64, workspace: &Workspace) -> Self {
        let ws = if workspace.half_extent_m.is_finite() && workspace.half_extent_m > 0.0 {
            *workspace
        } else {
            Workspace::cube(workspace.center, 0.1)
        };
        let mut rng = ChaCha8Rng::seed_from_u64(label_seed(seed, "distortion"));
        let length = preset.distortion_length_m;
        let position = Features::draw(&mut rng, length);
        let rotation = Features::draw(&mut rng, length);
        DistortionField {
            position: position.normalized(preset.accuracy_position_m, &ws),
            rotation: rotation.normalized(preset.accuracy_rotation_rad, &ws),
            metal: preset.metal.clone(),
        }
    }

    /// True if the field is zero everywhere.
    pub fn is_zero(&self) -> bool {
        self.position.is_none() && self.rotation.is_none()
    }

    /// The metal source's multiplier at `p` (1 without one).
    pub fn metal_factor(&self, p: &Vec3) -> f64 {
        match &self.metal {
            None => 1.0,
            Some(m) => {
                let d = (p - m.position_m).norm() / m.radius_m;
                1.0 + (m.strength - 1.0) / (1.0 + d * d * d)
            }
        }
    }

    /// Position error at `p` (tracker frame), m: the tracker reports p + error.
    pub fn position_error(&self, p: &Vec3) -> Vec3 {
        match &self.position {
            None => Vec3::zeros(),
            Some(f) => f.eval(p) * self.metal_factor(p),
        }
    }

    /// Rotation error at `p`, a rotation vector in the tracker frame, rad: the tracker reports
    /// exp(error)·R.
    pub fn rotation_error(&self, p: &Vec3) -> Vec3 {
        match &self.rotation {
            None => Vec3::zeros(),
            Some(f) => f.eval(p) * self.metal_factor(p),
        }
    }

    /// The pose the tracker reports for a sensor truly at `pose`, before jitter. The identity
    /// for a zero field, bit for bit.
    pub fn apply(&self, pose: &Iso3) -> Iso3 {
        let p = pose.translation.vector;
        let mut out = *pose;
        if self.position.is_some() {
            out.translation.vector = p + self.position_error(&p);
        }
        if self.rotation.is_some() {
            out.rotation = Quat::from_scaled_axis(self.rotation_error(&p)) * pose.rotation;
        }
        out
    }
}

/// A seed for the stream `label` of scenario `seed`: FNV-1a of the label, mixed with the seed
/// by SplitMix64.
pub(crate) fn label_seed(seed: u64, label: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut z = (seed ^ h).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_points(n: usize, half: f64, seed: u64) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| Vec3::from_fn(|_, _| (rng.random::<f64>() * 2.0 - 1.0) * half))
            .collect()
    }

    fn rms(v: impl Iterator<Item = Vec3>) -> f64 {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), e| (s + e.norm_squared(), n + 1));
        (s / n as f64).sqrt()
    }

    #[test]
    fn grid_rms_is_the_target() {
        let preset = TrackerPreset::trakstar();
        let ws = Workspace::cube(Vec3::new(0.0, 0.0, 0.05), 0.1);
        let f = DistortionField::new(&preset, 3, &ws);
        let pts: Vec<Vec3> = (0..GRID * GRID * GRID)
            .map(|n| {
                let u = |m: usize| (m as f64 + 0.5) / GRID as f64 * 2.0 - 1.0;
                ws.center + Vec3::new(u(n / (GRID * GRID)), u((n / GRID) % GRID), u(n % GRID)) * 0.1
            })
            .collect();
        let r = rms(pts.iter().map(|p| f.position_error(p)));
        assert!((r - 1.4e-3).abs() < 1e-12, "{r}");
        let r = rms(pts.iter().map(|p| f.rotation_error(p)));
        assert!((r - preset.accuracy_rotation_rad).abs() < 1e-12, "{r}");
    }

    #[test]
    fn zero_accuracy_is_exactly_zero() {
        let f = DistortionField::new(
            &TrackerPreset::ideal(),
            1,
            &Workspace::cube(Vec3::zeros(), 0.1),
        );
        assert!(f.is_zero());
        let pose = Iso3::new(Vec3::new(0.01, -0.02, 0.03), Vec3::new(0.3, 0.2, -0.1));
        assert_eq!(f.apply(&pose), pose);
    }

    #[test]
    fn metal_magnifies_near_the_source() {
        let mut preset = TrackerPreset::aurora();
        let plain = DistortionField::new(&preset, 5, &Workspace::cube(Vec3::zeros(), 0.1));
        let src = Vec3::new(0.05, 0.0, 0.05);
        preset.metal = Some(MetalSource {
            position_m: src,
            strength: 4.0,
            radius_m: 0.02,
        });
        let metal = DistortionField::new(&preset, 5, &Workspace::cube(Vec3::zeros(), 0.1));
        let e0 = plain.position_error(&src);
        let e1 = metal.position_error(&src);
        assert!((e1 - e0 * 4.0).norm() < 1e-15);
        let far = Vec3::new(-2.0, 0.0, 0.0);
        let ratio = metal.position_error(&far).norm() / plain.position_error(&far).norm();
        assert!((ratio - 1.0).abs() < 1e-4, "{ratio}");
        let near = src + Vec3::new(0.02, 0.0, 0.0);
        assert!((metal.metal_factor(&near) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn changing_one_accuracy_leaves_the_other_field() {
        let ws = Workspace::cube(Vec3::zeros(), 0.1);
        let a = TrackerPreset::trakstar();
        let mut b = a.clone();
        b.accuracy_rotation_rad *= 3.0;
        let fa = DistortionField::new(&a, 9, &ws);
        let fb = DistortionField::new(&b, 9, &ws);
        for p in random_points(20, 0.1, 1) {
            assert_eq!(fa.position_error(&p), fb.position_error(&p));
            assert!((fb.rotation_error(&p) - fa.rotation_error(&p) * 3.0).norm() < 1e-15);
        }
    }
}
