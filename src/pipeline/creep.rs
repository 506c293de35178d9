//! The guard's creep check: a sensor that slid on its disk (creeping in its holder), or whose
//! field alone is distorted, told from a contact by the two segments it joins.
//!
//! Sensor j sits on the end disk of segment j, which is the base disk of segment j + 1. Each
//! segment's end stands off the arc through its sensed orientation by a vector (in the world,
//! the tracker frame): u = p_j − p_{j−1} − R_{j−1}·a_j for segment j and v = p_{j+1} − p_j −
//! R_j·a_{j+1} for segment j + 1, a_k being the arc's end position in its base frame for the
//! relative orientation. A sensor that slid by d without turning adds +d to u and −d to v:
//! the two change *equally and oppositely*. A contact bends one segment off its arc (up to
//! 26 mm in `kastner-wall-z`) and the other hardly, or both one way; the catalogue's runs
//! without faults, contacts and all, keep the opposite part within 0.59 mm on Bajo & Simaan's
//! robot (docs/methods.md, "Sensor faults"). Each vector is read against its own mean over the
//! first samples (the static distortion and the robot's own shape stay in it), averaged over
//! [`CREEP_WINDOW_S`], and split into the part the shared sensor explains, e = (Δu − Δv)/2,
//! and the rest, s = (Δu + Δv)/2.

use std::collections::VecDeque;

use crate::math::Vec3;

use super::guard::{Reference, K_SIGMA, REFERENCE_SAMPLES};

/// The window the off-arc changes are averaged over, s: short, so that a creep is seen before
/// a method reads it (the paper's method took a 2.5 mm/s creep of sensor 1 for a contact
/// 0.64 s after it began, at 1.6 mm), long enough to average a few samples' jitter at 25 Hz.
pub const CREEP_WINDOW_S: f64 = 0.1;

/// How nearly opposite the two changes must be: their sum's half under this fraction of their
/// difference's half (a slid sensor: 0.3–2 % in the probe; a segment bent alone: 100 %).
pub const CREEP_OPPOSITE: f64 = 0.35;

/// What the check reads on one sample: the shared sensor's part e and the rest s, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepReading {
    pub e_m: f64,
    pub s_m: f64,
    /// How many samples the window averaged.
    pub n_window: usize,
}

impl CreepReading {
    /// The split of two off-arc changes into the shared sensor's part and the rest.
    pub fn of(du: Vec3, dv: Vec3, n_window: usize) -> Self {
        Self {
            e_m: ((du - dv) * 0.5).norm(),
            s_m: ((du + dv) * 0.5).norm(),
            n_window,
        }
    }

    /// Whether it says the shared sensor moved on its disk: its part over `bound_m` and the
    /// two changes nearly opposite.
    pub fn slid(&self, bound_m: f64) -> bool {
        self.e_m > bound_m && self.s_m < CREEP_OPPOSITE * self.e_m
    }
}

/// The bound on e for a tracker's jitter: `floor_m` (the robot's, `[guard] creep_bound_mm`)
/// or five standard deviations of the jitter's part in the norm of e, whichever is larger.
/// Per axis, e's jitter is √(1.5σ_p² + L²σ_r²/8)·√(1/n_w + 1/n_ref): (2n_j − n_{j−1} −
/// n_{j+1})/2 of the three sensors' positions, and the arcs' ends turning with the outer two
/// sensors' orientations by about L/2 each, for segments of length up to L.
pub fn creep_bound(
    floor_m: f64,
    jitter_position_m: f64,
    jitter_rotation_rad: f64,
    length_m: f64,
    n_window: usize,
) -> f64 {
    let per_sample =
        (1.5 * jitter_position_m.powi(2) + (length_m * jitter_rotation_rad).powi(2) / 8.0).sqrt();
    let averaged =
        per_sample * (1.0 / n_window.max(1) as f64 + 1.0 / REFERENCE_SAMPLES as f64).sqrt();
    floor_m.max(K_SIGMA * 3f64.sqrt() * averaged)
}

/// The creep check's state of one shared sensor: its reference and window.
#[derive(Debug, Clone, Default)]
pub struct Creep {
    u0: Reference,
    v0: Reference,
    /// The window's (t, Δu, Δv), oldest first.
    window: VecDeque<(f64, Vec3, Vec3)>,
}

impl Creep {
    /// Takes one sample's off-arc vectors of the two segments (world frame, m); the reading
    /// once the reference is known.
    pub fn push(&mut self, t_s: f64, u: Vec3, v: Vec3) -> Option<CreepReading> {
        // Both take every sample, so both are known from the same one.
        let (Some(u0), Some(v0)) = (self.u0.or_take(u), self.v0.or_take(v)) else {
            return None;
        };
        self.window.push_back((t_s, u - u0, v - v0));
        while self
            .window
            .front()
            .is_some_and(|(t0, _, _)| t_s - t0 > CREEP_WINDOW_S + 1e-9)
        {
            self.window.pop_front();
        }
        let n = self.window.len();
        let (su, sv) = self
            .window
            .iter()
            .fold((Vec3::zeros(), Vec3::zeros()), |(a, b), (_, u, v)| {
                (a + u, b + v)
            });
        Some(CreepReading::of(su / n as f64, sv / n as f64, n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use proptest::prelude::*;

    fn vec3() -> impl Strategy<Value = Vec3> {
        [-0.01f64..0.01, -0.01f64..0.01, -0.01f64..0.01].prop_map(|[x, y, z]| Vec3::new(x, y, z))
    }

    proptest! {
        /// The reading does not depend on the tracker's frame (both changes turned alike), and a
        /// slide added on top of any two changes moves the shared part by at most the slide.
        #[test]
        fn the_reading_is_frame_free_and_a_slide_moves_it_by_its_size(
            du in vec3(), dv in vec3(), d in vec3(), axis in vec3(),
        ) {
            let q = Quat::from_scaled_axis(axis * 100.0);
            let a = CreepReading::of(du, dv, 1);
            let b = CreepReading::of(q * du, q * dv, 1);
            prop_assert!((a.e_m - b.e_m).abs() < 1e-15 && (a.s_m - b.s_m).abs() < 1e-15);
            let slid = CreepReading::of(du + d, dv - d, 1);
            prop_assert!((slid.e_m - a.e_m).abs() <= d.norm() + 1e-15);
            prop_assert!((slid.s_m - a.s_m).abs() < 1e-15, "a slide leaves the rest alone");
        }
    }

    #[test]
    fn a_slid_sensor_is_all_shared_part_and_a_bent_segment_is_half() {
        let d = Vec3::new(1e-3, -2e-3, 0.5e-3);
        // Slid: +d on the segment it ends, −d on the one it starts.
        let slid = CreepReading::of(d, -d, 1);
        assert!((slid.e_m - d.norm()).abs() < 1e-15 && slid.s_m == 0.0);
        assert!(slid.slid(0.9 * d.norm()) && !slid.slid(1.1 * d.norm()));
        // One segment bent off its arc: as much rest as shared part.
        let bent = CreepReading::of(d, Vec3::zeros(), 1);
        assert!((bent.e_m - bent.s_m).abs() < 1e-15 && !bent.slid(0.0));
        // Both bent one way (a distal push): mostly rest.
        assert!(!CreepReading::of(d, 0.5 * d, 1).slid(0.0));
    }

    #[test]
    fn the_bound_is_the_floor_for_a_quiet_tracker_and_shrinks_with_averaging() {
        assert_eq!(
            creep_bound(1e-3, 0.1e-3, 0.05f64.to_radians(), 0.05, 8),
            1e-3
        );
        let loud = |n| creep_bound(0.0, 0.3e-3, 0.2f64.to_radians(), 0.05, n);
        assert!(loud(2) > loud(8) && loud(8) > 0.0);
        // Five sigma of the norm of three axes of σ_e with σ_e from the formula, by hand:
        // σ_p = 0.3 mm, no rotation, n_w = n_ref = 8: √1.5·0.3·0.5 mm.
        let by_hand = 5.0 * 3f64.sqrt() * 1.5f64.sqrt() * 0.3e-3 * 0.5;
        assert!((creep_bound(0.0, 0.3e-3, 0.0, 0.05, 8) - by_hand).abs() < 1e-15);
    }

    #[test]
    fn the_reading_is_against_the_first_samples_and_averaged_over_the_window() {
        let mut c = Creep::default();
        let u0 = Vec3::new(0.3e-3, 0.0, 0.0);
        let v0 = Vec3::new(0.0, 0.2e-3, 0.0);
        for i in 0..REFERENCE_SAMPLES {
            assert!(c.push(i as f64 * 0.0125, u0, v0).is_none());
        }
        // A static offset of both is no change.
        let r = c.push(0.1, u0, v0).unwrap();
        assert!(r.e_m < 1e-15 && r.s_m < 1e-15);
        // A step of the shared sensor at 0.2 s: the window's mean grows with its share of it.
        let d = Vec3::new(0.0, 0.0, 2e-3);
        let mut last = None;
        for i in 0..=16 {
            let t = 0.2 + i as f64 * 0.0125;
            last = c.push(t, u0 + d, v0 - d);
        }
        let r = last.unwrap();
        assert_eq!(r.n_window, 9, "0.1 s at 80 Hz, both ends");
        assert!((r.e_m - 2e-3).abs() < 1e-12 && r.s_m < 1e-12, "{r:?}");
    }
}
