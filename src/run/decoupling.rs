//! Measures a decoupling test on the simulated disks (the seed's camera): at each step's
//! instant, the bend of the actuated segment and of every other one.

use crate::math::Iso3;
use crate::results::{CouplingStep, Decoupling};
use crate::scenario::DecouplingStep;
use crate::sim::Snapshot;

/// The bend of a segment whose disks (base first) have `disks` poses: the angle between its
/// base and end disks' axes, rad — the seed's θ_i as a camera sees it, whatever the plane.
///
/// # Examples
/// ```
/// use axode::math::{iso3, rot_y, Vec3};
/// use axode::run::segment_bend_rad;
/// let base = iso3(&Vec3::zeros(), &rot_y(0.1));
/// let end = iso3(&Vec3::new(0.0, 0.0, 0.05), &rot_y(0.4));
/// assert!((segment_bend_rad(&[base, end]) - 0.3).abs() < 1e-12);
/// ```
pub fn segment_bend_rad(disks: &[Iso3]) -> f64 {
    let (Some(base), Some(end)) = (disks.first(), disks.last()) else {
        return 0.0;
    };
    let z0 = base.rotation * nalgebra::Vector3::z();
    let z1 = end.rotation * nalgebra::Vector3::z();
    // atan2 of |z0 × z1| and z0 · z1 stays accurate near 0, where the acos of the dot does not.
    z0.cross(&z1).norm().atan2(z0.dot(&z1))
}

/// Takes each planned step's measurement at the first physics step at or after its instant.
pub(super) struct DecouplingProbe<'a> {
    plan: &'a [DecouplingStep],
    measured: Vec<CouplingStep>,
}

impl<'a> DecouplingProbe<'a> {
    pub(super) fn new(plan: &'a [DecouplingStep]) -> Self {
        Self {
            plan,
            measured: Vec::with_capacity(plan.len()),
        }
    }

    /// Reads `snap` (its `t_s` on the scenario's clock) if a step is due.
    pub(super) fn observe(&mut self, snap: &Snapshot) {
        while let Some(step) = self.plan.get(self.measured.len()) {
            if snap.t_s < step.at_s - 1e-9 {
                return;
            }
            let bends: Vec<f64> = snap.disks.iter().map(|d| segment_bend_rad(d)).collect();
            let coupling = bends
                .iter()
                .enumerate()
                .filter(|(i, _)| i + 1 != step.segment)
                .map(|(_, b)| *b)
                .fold(0.0, f64::max);
            self.measured.push(CouplingStep {
                t_s: snap.t_s,
                segment: step.segment,
                commanded_bend_deg: step.commanded_bend_rad.to_degrees(),
                achieved_bend_deg: bends.get(step.segment - 1).map_or(0.0, |b| b.to_degrees()),
                coupling_deg: coupling.to_degrees(),
            });
        }
    }

    pub(super) fn finish(self, n_segments: usize) -> Option<Decoupling> {
        Decoupling::of(self.measured, n_segments)
    }
}
