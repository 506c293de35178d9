//! One segment as an elastic beam bent by its actuation lines and, optionally, pushed by a point
//! force at one disk (docs/methods.md "`beam`"): the model behind the `beam` localizer.
//!
//! The backbone between consecutive disks is a short arc of length h = L/N with a constant
//! bending vector β_m (a rotation vector in the frame of the disk below the gap, no twist). A
//! line at a fixed offset r_i in every disk changes length by −r_i·(Σ_m β_m × ẑ) (exact for
//! arcs), so the lines, held at their commanded lengths, fix only the sum Σ_m β_m = B, the
//! segment's total bending: B = (θ0 − θ_L)·Rz(−δ)ŷ for the commanded ψ, the same sum the
//! actuation unit is calibrated on (docs/physics.md). How the sum is shared among the gaps is
//! set by equilibrium. Cut the beam in gap m: the part beyond the cut feels the lines' moment,
//! which is the same vector m_L in every gap's frame (the lines run parallel to the backbone at
//! fixed offsets), the moment of the contact force F about the cut if the contact disk j lies
//! beyond it (m ≤ j), and the gap's elastic moment −(EI/h)·β_m. So
//!
//!   β_m = (m_L + g_m)/k,  g_m = [R_mᵀ((p_c − c_m) × F)]_xy for m ≤ j, 0 beyond,  k = EI/h,
//!
//! with c_m, R_m the point and frame in the middle of gap m and p_c the contact point on disk j's
//! rim. Summing over the gaps fixes m_L by the lines: β_m = B/N + (g_m − ḡ)/k, ḡ = Σ_m g_m / N.
//! Without a force every gap bends B/N: the constant-curvature arc of eqs (4)–(5). The lever arms
//! depend on the bent shape, so the shape is found by a fixed-point iteration from that arc.

use super::Bend;
use crate::math::{sinc, Iso3, Vec3};
use crate::robot::Segment;
use nalgebra::{DMatrix, DVector, Translation3, UnitQuaternion, Vector2};

/// A gap's rotation vector in the frame of the disk below it (x and y; no twist), rad.
pub type GapRotation = Vector2<f64>;

/// Iterations of the lever arms before the shape is taken as it is.
const MAX_ITERATIONS: usize = 200;
/// The largest change of any gap's bend, rad, below which the shape has converged.
const TOLERANCE_RAD: f64 = 1e-13;
/// Newton's steps where the plain iteration did not converge, and its difference step, rad.
const NEWTON_ITERATIONS: usize = 40;
const NEWTON_STEP_RAD: f64 = 1e-7;
/// Below this in-plane force, N, the contact point slides from the rim to the disk's centre, so
/// that the model is smooth through F = 0 (the rim point's side is the force's direction).
const RIM_FORCE_SCALE_N: f64 = 1e-3;

/// A point force on one disk: the disk (1..=N) and the force on it, N, in the segment's base
/// frame {B_k}. It acts on the disk's rim, on the side it pushes from (a rod or wall touching
/// the disk's edge pushes it towards its centre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    pub disk: usize,
    pub force_in_b: Vec3,
}

/// A segment's geometry and stiffness, as the beam model needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSegment {
    /// Number of gaps N (= disks above the base).
    pub gaps: usize,
    /// Arc length of one gap, h = L/N, m.
    pub pitch_m: f64,
    /// Bending stiffness of one gap, k = EI/h, N·m/rad.
    pub k_gap_n_m: f64,
    /// The disks' radius, m: where on a disk a contact force acts.
    pub disk_radius_m: f64,
}

/// The bent segment: every disk's pose in {B_k} (index 0 is {B_k} itself, N the end disk) and
/// every gap's rotation.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamShape {
    pub disks_in_b: Vec<Iso3>,
    pub gap_rotations: Vec<GapRotation>,
    /// Whether the lever arms' iteration converged (a force far beyond what the beam carries
    /// in small steps may not).
    pub converged: bool,
}

impl BeamSegment {
    pub fn of(seg: &Segment) -> Self {
        let pitch_m = seg.disk_pitch_m();
        Self {
            gaps: seg.disks,
            pitch_m,
            k_gap_n_m: seg.bending_stiffness_n_m2 / pitch_m,
            disk_radius_m: seg.disk_radius_m,
        }
    }

    /// The beam with its stiffness scaled by `factor` (what a model with a wrong EI uses).
    pub fn with_stiffness_scaled(self, factor: f64) -> Self {
        Self {
            k_gap_n_m: self.k_gap_n_m * factor,
            ..self
        }
    }

    /// The segment's shape for total bending `bend` (the end disk's, [`Bend`]) and an optional
    /// point load.
    ///
    /// # Examples
    /// Without a load the shape is the constant-curvature arc:
    /// ```
    /// # use axode::robot::Robot;
    /// use axode::kinematics::{end_disk_in_base, BeamSegment, Bend};
    /// use axode::sample::Psi;
    /// # let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    /// let seg = &robot.segments[1];
    /// let psi = Psi { theta_l: 1.0, delta: 0.4 };
    /// let shape = BeamSegment::of(seg).shape(Bend::of_psi(psi), None);
    /// let arc = end_disk_in_base(seg, psi);
    /// let end = shape.disks_in_b.last().unwrap();
    /// assert!((end.translation.vector - arc.translation.vector).norm() < 1e-12);
    /// ```
    pub fn shape(&self, bend: Bend, load: Option<&PointLoad>) -> BeamShape {
        let n = self.gaps;
        // The end disk's rotation vector is Θ·Rz(−δ)ŷ = (b_y, b_x, 0) (the Bend chart).
        let even = GapRotation::new(bend.y, bend.x) / n as f64;
        let bends = vec![even; n];
        let Some(load) =
            load.filter(|l| (1..=n).contains(&l.disk) && l.force_in_b != Vec3::zeros())
        else {
            return self.compose(bends, true);
        };
        let (mut bends, mut converged) = self.iterate(bends, even, load);
        if !converged {
            // Large forces on a soft segment: the lever arms move more than the bends they set,
            // and the plain iteration wanders; Newton's method on the same equilibrium, from
            // the arc (the iteration's converged answers are left as they were).
            (bends, converged) = self.newton(vec![even; n], even, load);
        }
        self.compose(bends, converged)
    }

    /// The plain fixed-point iteration from `bends`: the last bends, and whether they converged.
    fn iterate(
        &self,
        mut bends: Vec<GapRotation>,
        even: GapRotation,
        load: &PointLoad,
    ) -> (Vec<GapRotation>, bool) {
        for _ in 0..MAX_ITERATIONS {
            let next = self.equilibrium(&bends, even, load);
            let change = next
                .iter()
                .zip(&bends)
                .map(|(a, b)| (a - b).amax())
                .fold(0.0, f64::max);
            bends = next;
            if change < TOLERANCE_RAD {
                return (bends, true);
            }
        }
        (bends, false)
    }

    /// The gaps' bends that equilibrium gives the lever arms of `bends` (the iteration's map
    /// β ↦ B/N + (g(β) − ḡ(β))/k; its fixed point is the shape).
    fn equilibrium(
        &self,
        bends: &[GapRotation],
        even: GapRotation,
        load: &PointLoad,
    ) -> Vec<GapRotation> {
        let n = self.gaps;
        let (disks, mids) = self.frames(bends);
        let p_c = self.contact_point(&disks[load.disk], &load.force_in_b);
        let g: Vec<GapRotation> = (1..=n)
            .map(|m| {
                if m > load.disk {
                    return GapRotation::zeros();
                }
                let (c_m, r_m) = (&mids[m - 1].translation.vector, &mids[m - 1].rotation);
                let local = r_m.inverse() * (p_c - c_m).cross(&load.force_in_b);
                GapRotation::new(local.x, local.y)
            })
            .collect();
        let mean = g.iter().sum::<GapRotation>() / n as f64;
        g.iter()
            .map(|g_m| even + (g_m - mean) / self.k_gap_n_m)
            .collect()
    }

    /// Newton's method on r(β) = Φ(β) − β ([`Self::equilibrium`] Φ), its Jacobian by central
    /// differences, each step halved until it lowers the largest residual; the bends with the
    /// smallest residual found, and whether it fell below the tolerance.
    fn newton(
        &self,
        start: Vec<GapRotation>,
        even: GapRotation,
        load: &PointLoad,
    ) -> (Vec<GapRotation>, bool) {
        let dim = 2 * self.gaps;
        let flat =
            |b: &[GapRotation]| DVector::from_iterator(dim, b.iter().flat_map(|g| [g.x, g.y]));
        let unflat = |v: &DVector<f64>| -> Vec<GapRotation> {
            (0..self.gaps)
                .map(|m| GapRotation::new(v[2 * m], v[2 * m + 1]))
                .collect()
        };
        let residual = |x: &DVector<f64>| flat(&self.equilibrium(&unflat(x), even, load)) - x;
        let mut x = flat(&start);
        let mut r = residual(&x);
        for _ in 0..NEWTON_ITERATIONS {
            if r.amax() < TOLERANCE_RAD {
                return (unflat(&x), true);
            }
            let mut jacobian = DMatrix::zeros(dim, dim);
            for i in 0..dim {
                let mut plus = x.clone();
                let mut minus = x.clone();
                plus[i] += NEWTON_STEP_RAD;
                minus[i] -= NEWTON_STEP_RAD;
                jacobian.set_column(
                    i,
                    &((residual(&plus) - residual(&minus)) / (2.0 * NEWTON_STEP_RAD)),
                );
            }
            let Some(step) = jacobian.lu().solve(&(-&r)) else {
                break;
            };
            let mut scale = 1.0;
            let improved = loop {
                let trial = &x + &step * scale;
                let r_trial = residual(&trial);
                if r_trial.amax() < r.amax() {
                    break Some((trial, r_trial));
                }
                scale /= 2.0;
                if scale < 1e-6 {
                    break None;
                }
            };
            let Some((next, r_next)) = improved else {
                break;
            };
            (x, r) = (next, r_next);
        }
        let converged = r.amax() < TOLERANCE_RAD;
        (unflat(&x), converged)
    }

    /// Where a force acts on a disk: its rim on the side it pushes from, sliding to the centre
    /// as the in-plane force vanishes.
    fn contact_point(&self, disk: &Iso3, force_in_b: &Vec3) -> Vec3 {
        let local = disk.rotation.inverse() * force_in_b;
        let in_plane = Vec3::new(local.x, local.y, 0.0);
        let scale = (in_plane.norm_squared() + RIM_FORCE_SCALE_N * RIM_FORCE_SCALE_N).sqrt();
        disk.transform_point(&(-self.disk_radius_m * in_plane / scale).into())
            .coords
    }

    fn compose(&self, gap_rotations: Vec<GapRotation>, converged: bool) -> BeamShape {
        let (disks_in_b, _) = self.frames(&gap_rotations);
        BeamShape {
            disks_in_b,
            gap_rotations,
            converged,
        }
    }

    /// Every disk's pose and every gap's middle frame for the gaps' bends.
    fn frames(&self, bends: &[GapRotation]) -> (Vec<Iso3>, Vec<Iso3>) {
        let mut disks = Vec::with_capacity(bends.len() + 1);
        let mut mids = Vec::with_capacity(bends.len());
        let mut pose = Iso3::identity();
        disks.push(pose);
        for b in bends {
            // A constant-curvature arc is its first half twice over.
            let half = gap_arc(self.pitch_m / 2.0, &(b / 2.0));
            let mid = pose * half;
            mids.push(mid);
            pose = mid * half;
            disks.push(pose);
        }
        (disks, mids)
    }
}

/// The end of an arc of length `length_m` whose frame turns by the rotation vector `bend` (in
/// its start frame, no twist): it bends towards `bend` × ẑ.
fn gap_arc(length_m: f64, bend: &GapRotation) -> Iso3 {
    let axis = Vec3::new(bend.x, bend.y, 0.0);
    let h = axis.norm() / 2.0;
    // Everything from one sin_cos of α/2 (the beam's fits spend most of their time here):
    // (1 − cos α)/α² = sinc²(α/2)/2, sinc α = sinc(α/2) cos(α/2), and the rotation's
    // quaternion is (cos(α/2), sinc(α/2) axis/2), all finite at α = 0.
    let (sin_h, cos_h) = h.sin_cos();
    let sinc_h = if h < 1e-4 { sinc(h) } else { sin_h / h };
    let p =
        length_m * (0.5 * sinc_h * sinc_h * axis.cross(&Vec3::z()) + sinc_h * cos_h * Vec3::z());
    let v = axis * (0.5 * sinc_h);
    Iso3::from_parts(
        Translation3::from(p),
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(cos_h, v.x, v.y, 0.0)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rot3;

    /// Where the plain iteration converges, Newton's method from the arc finds the same shape;
    /// where it does not (a large force on the soft segment 3), Newton's shape is a fixed point
    /// of the same equilibrium, and the one that raising the force in small Newton steps from
    /// the arc follows (the same branch, not another solution).
    #[test]
    fn newtons_shape_is_the_iterations_fixed_point_and_reaches_it_under_large_forces() {
        let robot = crate::robot::Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
        let beam = BeamSegment::of(&robot.segments[2]);
        let bend = Bend::of_psi(crate::sample::Psi {
            theta_l: 0.9,
            delta: 0.3,
        });
        let even = GapRotation::new(bend.y, bend.x) / beam.gaps as f64;
        let arc = vec![even; beam.gaps];
        let close = |a: &[GapRotation], b: &[GapRotation], tol: f64| {
            a.iter().zip(b).all(|(x, y)| (x - y).amax() < tol)
        };
        let moderate = PointLoad {
            disk: 4,
            force_in_b: Vec3::new(0.3, -0.2, 0.05),
        };
        let (plain, ok) = beam.iterate(arc.clone(), even, &moderate);
        let (newton, newton_ok) = beam.newton(arc.clone(), even, &moderate);
        assert!(ok && newton_ok && close(&plain, &newton, 1e-12));
        for (disk, f) in [
            (3, Vec3::new(2.0, 0.5, 0.0)),
            (5, Vec3::new(-1.0, 1.5, 0.2)),
        ] {
            let load = PointLoad {
                disk,
                force_in_b: f,
            };
            let (_, plain_ok) = beam.iterate(arc.clone(), even, &load);
            assert!(
                !plain_ok,
                "disk {disk}: the plain iteration converged: no test of Newton"
            );
            let shape = beam.shape(bend, Some(&load));
            assert!(shape.converged, "disk {disk}: Newton did not converge");
            let again = beam.equilibrium(&shape.gap_rotations, even, &load);
            assert!(
                close(&again, &shape.gap_rotations, 1e-13),
                "disk {disk}: not a fixed point"
            );
            assert!(shape.gap_rotations.iter().any(|b| (b - even).amax() > 0.05));
            let mut stepped = arc.clone();
            for i in 1..=20 {
                let part = PointLoad {
                    disk,
                    force_in_b: f * (i as f64 / 20.0),
                };
                let (b, ok) = beam.newton(stepped, even, &part);
                assert!(ok, "disk {disk}: load step {i} did not converge");
                stepped = b;
            }
            assert!(
                close(&shape.gap_rotations, &stepped, 1e-11),
                "disk {disk}: another branch"
            );
        }
    }

    /// A gap's arc against its definition: the frame turned by the rotation vector's fraction
    /// s/L at arc length s, its position the integral of that frame's ẑ (Simpson).
    #[test]
    fn a_gaps_arc_is_the_integral_of_its_turning_frame() {
        let length_m = 7.5e-3;
        for (x, y) in [
            (0.0, 0.0),
            (1e-9, -2e-9),
            (3e-5, 1e-5),
            (0.02, -0.05),
            (0.3, 0.2),
            (-1.1, 0.4),
        ] {
            let bend = GapRotation::new(x, y);
            let axis = Vec3::new(x, y, 0.0);
            let arc = gap_arc(length_m, &bend);
            let steps = 2000;
            let z_at = |s: f64| Rot3::from_scaled_axis(axis * (s / length_m)) * Vec3::z();
            let h = length_m / steps as f64;
            let mut p = z_at(0.0) + z_at(length_m);
            for i in 1..steps {
                p += z_at(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            p *= h / 3.0;
            assert!(
                (arc.translation.vector - p).norm() < 1e-15,
                "{x} {y}: {:?} {p:?}",
                arc.translation
            );
            let r = Rot3::from_scaled_axis(axis);
            let off = arc.rotation.to_rotation_matrix().matrix() - r.matrix();
            assert!(off.norm() < 1e-15, "{x} {y}: {off}");
            assert!((arc.rotation.norm() - 1.0).abs() < 1e-15);
            // `frames` composes each gap from its half (the middle frame it needs anyway).
            let half = gap_arc(length_m / 2.0, &(bend / 2.0));
            let twice = half * half;
            assert!((twice.translation.vector - arc.translation.vector).norm() < 1e-17);
            assert!((twice.rotation.coords - arc.rotation.coords).norm() < 1e-15);
        }
    }
}
