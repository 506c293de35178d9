//! Backbones and tendons as paths through the disks' holes: their lengths, the forces their
//! tension puts on the disks, and the calibrated map from a commanded ψ to actuator lengths.

use super::build::Layout;
use super::skeleton::gap_rotation;
use crate::math::{Iso3, Vec3, THETA_0};
use crate::robot::{Drive, Robot, Routing};
use crate::sample::Psi;
use nalgebra::{Translation3, UnitVector3};

/// One backbone or tendon: the holes it runs through, bottom to top.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorPath {
    /// Segment it actuates (1-based) and its index i within the segment.
    pub segment: usize,
    pub index: usize,
    pub drive: Drive,
    /// The drive's saturation, N (the robot file's `max_tension_n`; ∞ for none).
    pub max_tension_n: f64,
    /// Hole position in the disk frame: radius and angle (the same in every disk it passes),
    /// fixed when the path is built; private, so that `hole_xy_m` cannot go stale.
    radius_m: f64,
    angle_rad: f64,
    /// Global disks it passes, from the first one it leaves (top face) to the end disk it is
    /// fixed to (bottom face).
    pub disks: Vec<usize>,
    /// The disk where it leaves the central tube of the proximal segments (central routing
    /// beyond segment 1): its tension also pulls that disk along −z there.
    pub tube_exit: Option<usize>,
    /// The hole in the disk plane, (r·cos φ, r·sin φ) of `radius_m` and `angle_rad` as built, m:
    /// every piece reads it at every step, and its sine and cosine, recomputed there, were
    /// 0.4 % of a trial's instructions (docs/measurements.md, "Whole-trial throughput").
    hole_xy_m: (f64, f64),
}

impl ActuatorPath {
    /// The hole's radius from the disk centre, m.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// The hole's angle in the disk frame, rad.
    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    /// The hole's position in disk g's frame, on its top (`true`) or bottom face.
    pub fn hole_local(&self, layout: &Layout, g: usize, top: bool) -> Vec3 {
        let half = 0.5 * layout.height_m[g];
        let (x, y) = self.hole_xy_m;
        Vec3::new(x, y, if top { half } else { -half })
    }

    /// The straight pieces across the gaps: (lower disk, its top hole, upper disk, its bottom
    /// hole), in world coordinates for the given disk poses.
    pub fn pieces<'a>(
        &'a self,
        layout: &'a Layout,
        poses: &'a [Iso3],
    ) -> impl Iterator<Item = (usize, Vec3, usize, Vec3)> + 'a {
        self.disks.windows(2).map(move |w| {
            let a = poses[w[0]] * nalgebra::Point3::from(self.hole_local(layout, w[0], true));
            let b = poses[w[1]] * nalgebra::Point3::from(self.hole_local(layout, w[1], false));
            (w[0], a.coords, w[1], b.coords)
        })
    }

    /// Length across the gaps (the part that changes; the lengths inside disks are fixed), m:
    /// the pieces' signed lengths ([`chord`]).
    pub fn length_m(&self, layout: &Layout, poses: &[Iso3]) -> f64 {
        self.pieces(layout, poses)
            .map(|(lower, a, upper, b)| chord(poses, lower, a, upper, b).1)
            .sum()
    }
}

/// A piece of line from `a` on disk `lower` to `b` on disk `upper` as the line runs it: its
/// direction (the way the tension pulls `a`) and its signed length, m.
///
/// A gap that closes on a hole brings the hole's two ends together: the piece's length is
/// 2ρ·sin(β0 − β/2) (docs/physics.md, "The SCD skeleton"), zero at β = 2β0 — DESectBot's 16°,
/// where its stops are. A stop lets the gap overshoot a little under a large tension, and
/// b − a then points back down the line. The line cannot turn back on itself, so its length
/// goes on through zero (negative: the disks overlap at the hole) and its direction stays the
/// way it ran, along the two disks' axes. Read as |b − a| along b − a, the piece's length
/// would turn back up through zero and its pull flip to the other side of the gap in one step,
/// throwing the gap back by degrees under a wound-up tendon (docs/physics.md, "The SCD
/// skeleton"). Elsewhere this is |b − a| along b − a, to the bit.
pub fn chord(poses: &[Iso3], lower: usize, a: Vec3, upper: usize, b: Vec3) -> (Vec3, f64) {
    chord_between(
        a,
        b,
        &(poses[lower].rotation * Vec3::z()),
        &(poses[upper].rotation * Vec3::z()),
    )
}

/// [`chord`] with the two disks' axes in the world (`rotation · ẑ`) given.
fn chord_between(a: Vec3, b: Vec3, z_lower: &Vec3, z_upper: &Vec3) -> (Vec3, f64) {
    let d = b - a;
    let l = d.norm();
    let along = z_lower + z_upper;
    if l == 0.0 {
        (along.normalize(), 0.0)
    } else if d.dot(&along) >= 0.0 {
        (d / l, l)
    } else {
        (-d / l, -l)
    }
}

/// One straight piece of a path at some disk poses: from `a` on disk `lower` to `b` on disk
/// `upper` (world), its [`chord`] direction `u` and signed length `l_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub lower: usize,
    pub a: Vec3,
    pub upper: usize,
    pub b: Vec3,
    pub u: Vec3,
    pub l_m: f64,
}

/// Every path's pieces at one set of disk poses, and each path's length: the servo reads the
/// lengths, the tensions the pieces, and a snapshot the lengths again, so one step's geometry
/// is worked out once (it was a tenth of a trial's instructions worked out three times;
/// docs/measurements.md, "Whole-trial throughput"). The same bits as [`ActuatorPath::pieces`]
/// and [`ActuatorPath::length_m`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PathsAt {
    /// Path `p`'s pieces are `pieces[starts[p]..starts[p + 1]]`, bottom to top.
    pieces: Vec<Piece>,
    starts: Vec<usize>,
    lengths_m: Vec<f64>,
    /// Each disk's axis in the world, `rotation · ẑ` (a piece's [`chord`] reads both ends').
    z_axes: Vec<Vec3>,
}

impl PathsAt {
    /// Works the paths out at `poses` (reusing this value's buffers).
    pub fn update(&mut self, paths: &[ActuatorPath], layout: &Layout, poses: &[Iso3]) {
        self.z_axes.clear();
        self.z_axes
            .extend(poses.iter().map(|p| p.rotation * Vec3::z()));
        self.pieces.clear();
        self.pieces
            .reserve(paths.iter().map(|p| p.disks.len().saturating_sub(1)).sum());
        self.starts.clear();
        self.starts.reserve(paths.len() + 1);
        self.lengths_m.clear();
        self.lengths_m.reserve(paths.len());
        for path in paths {
            let start = self.pieces.len();
            self.starts.push(start);
            for (lower, a, upper, b) in path.pieces(layout, poses) {
                let (u, l_m) = chord_between(a, b, &self.z_axes[lower], &self.z_axes[upper]);
                self.pieces.push(Piece {
                    lower,
                    a,
                    upper,
                    b,
                    u,
                    l_m,
                });
            }
            self.lengths_m
                .push(self.pieces[start..].iter().map(|p| p.l_m).sum());
        }
        self.starts.push(self.pieces.len());
    }

    /// Path `p`'s pieces, bottom to top.
    pub fn pieces(&self, p: usize) -> &[Piece] {
        &self.pieces[self.starts[p]..self.starts[p + 1]]
    }

    /// Disk g's axis in the world, `rotation · ẑ`.
    pub fn z_axis(&self, g: usize) -> Vec3 {
        self.z_axes[g]
    }

    /// Each path's length across the gaps, m ([`ActuatorPath::length_m`]).
    pub fn lengths_m(&self) -> &[f64] {
        &self.lengths_m
    }
}

/// Every actuator of the robot, segment by segment.
pub fn actuator_paths(robot: &Robot, layout: &Layout) -> Vec<ActuatorPath> {
    let mut paths = Vec::new();
    for (i, seg) in robot.segments.iter().enumerate() {
        let k = i + 1;
        let a = &seg.actuation;
        let (first, tube_exit) = match (a.routing, k) {
            (_, 1) => (0, None),
            (Routing::Central, _) => {
                let start = layout.segment_start[i];
                (start, Some(start))
            }
            (Routing::Offset, _) => (0, None),
        };
        let last = layout.global(k, seg.disks);
        for index in 0..a.count {
            let (radius_m, angle_rad) = (a.pitch_radius_m, a.angle_rad(index));
            paths.push(ActuatorPath {
                segment: k,
                index,
                drive: a.drive,
                max_tension_n: a.max_tension_n,
                radius_m,
                angle_rad,
                disks: (first..=last).collect(),
                tube_exit,
                hole_xy_m: (radius_m * angle_rad.cos(), radius_m * angle_rad.sin()),
            });
        }
    }
    paths
}

/// Disk poses (world = robot base) of the chain when every gap of segment k bends by
/// (θ0 − θ_L)/N_k about Rz(−δ_k)·ŷ: the constant-curvature shape, discretised as the
/// simulated robot is (ball joints in the middle of each gap). An SCD segment's gaps bend about
/// their own axes only; they take the same bend projected on their axis, twice over
/// (`skeleton::gap_rotation`).
pub fn equal_gap_poses(robot: &Robot, layout: &Layout, psi: &[Psi]) -> Vec<Iso3> {
    let mut poses = Vec::with_capacity(layout.n_disks());
    poses.push(Iso3::identity());
    for g in 1..layout.n_disks() {
        let (k, j) = layout.owner[g];
        let seg = &robot.segments[k - 1];
        let alpha = (THETA_0 - psi[k - 1].theta_l) / seg.disks as f64;
        let (s, c) = psi[k - 1].delta.sin_cos();
        let half = Translation3::new(0.0, 0.0, 0.5 * layout.pitch_m[g]);
        let axis = UnitVector3::new_normalize(Vec3::new(s, c, 0.0));
        let bend = Iso3::from_parts(Translation3::identity(), gap_rotation(seg, j, &axis, alpha));
        let prev = poses[g - 1];
        poses.push(prev * half * bend * half);
    }
    poses
}

/// The calibrated actuation unit: the length of each actuator (in `actuator_paths` order) at
/// which the simulated chain takes the constant-curvature shape of ψ. docs/design.md explains why
/// eq (13) alone, made for a continuous backbone, misses by a degree on a chain of disks.
pub fn calibrated_lengths_m(robot: &Robot, psi: &[Psi]) -> Vec<f64> {
    let layout = Layout::new(robot);
    calibrated_lengths_on_m(robot, &layout, &actuator_paths(robot, &layout), psi)
}

/// [`calibrated_lengths_m`] on the `layout` and `paths` of `robot` built once (the simulator
/// keeps both): the same lengths, without rebuilding both at every commanded step (that was
/// 30 % of a command's cost; docs/measurements.md, "Whole-trial throughput").
pub(super) fn calibrated_lengths_on_m(
    robot: &Robot,
    layout: &Layout,
    paths: &[ActuatorPath],
    psi: &[Psi],
) -> Vec<f64> {
    let poses = equal_gap_poses(robot, layout, psi);
    let mut at = PathsAt::default();
    at.update(paths, layout, &poses);
    at.lengths_m
}

#[cfg(test)]
mod tests {
    use super::{actuator_paths, chord, Layout};
    use crate::math::{Iso3, Vec3};
    use crate::robot::Robot;

    /// A gap of DESectBot's SCD disks (pitch 2.25 mm, height 1.62 mm, holes at r = 2.25 mm)
    /// turned by β about x at its middle: the piece through the hole on the inside of the bend
    /// is the closed form l(β) = 2(h cos(β/2) − r sin(β/2)), h = (pitch − height)/2, through
    /// zero at 2β0 = 2·atan(h/r) ≈ 16° and negative beyond (the disks overlapping at the hole,
    /// as a soft stop lets them), and its direction turns smoothly through it; the hole on the
    /// outside is |b − a| as before, bit for bit.
    #[test]
    fn a_piece_closed_past_its_hole_keeps_shortening_and_pulling_the_same_way() {
        let (pitch, height, r): (f64, f64, f64) = (2.25e-3, 1.62e-3, 2.25e-3);
        let h = 0.5 * (pitch - height);
        let two_beta0 = 2.0 * (h / r).atan();
        assert!((two_beta0.to_degrees() - 16.0).abs() < 0.1);
        let mut last_u: Option<Vec3> = None;
        for i in 0..=200 {
            let beta = (i as f64 * 0.1).to_radians();
            // Lower disk at the origin, the upper one turned by β about x at the gap's middle.
            let lower = Iso3::identity();
            let pivot = Iso3::translation(0.0, 0.0, 0.5 * pitch);
            let turn = Iso3::rotation(Vec3::x() * beta);
            let upper = pivot * turn * Iso3::translation(0.0, 0.0, 0.5 * pitch);
            let poses = [lower, upper];
            // Turning about +x lifts +y: the inside of the bend is −y.
            for (lever, inside) in [(-r, true), (r, false)] {
                let a = lower * nalgebra::Point3::new(0.0, lever, 0.5 * height);
                let b = upper * nalgebra::Point3::new(0.0, lever, -0.5 * height);
                let (u, l) = chord(&poses, 0, a.coords, 1, b.coords);
                let signed = if inside { 1.0 } else { -1.0 };
                let closed = 2.0 * (h * (0.5 * beta).cos() - signed * r * (0.5 * beta).sin());
                assert!(
                    (l - closed).abs() < 1e-15,
                    "β {i}/10°: {l} against {closed}"
                );
                if !inside {
                    let d = b.coords - a.coords;
                    assert_eq!((u, l), (d / d.norm(), d.norm()));
                } else {
                    if let Some(prev) = last_u {
                        assert!(u.dot(&prev) > 0.99, "β {i}/10°: the pull turned over");
                    }
                    last_u = Some(u);
                }
            }
        }
        assert!(last_u.is_some());
    }

    #[test]
    fn a_hole_is_where_its_radius_and_angle_put_it() {
        // The hole kept from the path's radius and angle against the closed form r(cos φ, sin φ),
        // on the disk's top and bottom faces, bit for bit, on every path of both robots.
        for name in ["bajo2012", "desectbot"] {
            let robot = Robot::load(format!("scenes/robots/{name}.toml").as_ref()).unwrap();
            let layout = Layout::new(&robot);
            let paths = actuator_paths(&robot, &layout);
            assert!(paths.len() >= 6, "{name}: {} paths", paths.len());
            for p in &paths {
                for &g in &p.disks {
                    let half = 0.5 * layout.height_m[g];
                    let (r, phi) = (p.radius_m, p.angle_rad);
                    for (top, z) in [(true, half), (false, -half)] {
                        let want = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                        assert_eq!(p.hole_local(&layout, g, top), want, "{name} {p:?} disk {g}");
                    }
                }
            }
        }
    }
}
