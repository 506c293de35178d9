//! Coulomb-plus-viscous friction of an actuation line where it slides through the disks' holes
//! and through the proximal segments' central tube: the capstan law at every bend of its path,
//! with Dahl's presliding state in place of the sign of the sliding. docs/physics.md ("Line
//! friction") derives it.
//!
//! Along the path, proximal to distal, the line passes a list of [`Bend`]s:
//! - central routing beyond segment 1: one bend per joint of the central tube (disks 0 to the
//!   exit disk e, the angle between consecutive disk axes), then the bend out of the tube into
//!   the first piece (exit disk's axis to the piece);
//! - otherwise: the bend out of the robot base's hole into the first piece;
//! - then one bend per disk between two pieces: the angle from the piece below to the disk's
//!   hole axis plus the angle from there to the piece above (the hole runs along the disk's
//!   axis, so the line turns twice in each disk).
//!
//! The tension after the bends that lead into piece j is the tension that piece carries.

use super::actuation::{chord, ActuatorPath};
use super::build::Layout;
use crate::math::{Iso3, Vec3};

/// A line's friction coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineCoefficients {
    /// Coulomb coefficient μ (capstan law), ≥ 0.
    pub coulomb: f64,
    /// Viscous coefficient per bend (one bend per disk the line slides through), N·s/m, ≥ 0.
    pub viscous_n_s_m: f64,
}

impl LineCoefficients {
    /// Whether the line is ideal (no friction at all).
    pub fn is_ideal(&self) -> bool {
        self.coulomb == 0.0 && self.viscous_n_s_m == 0.0
    }
}

/// One place where the line turns or slides through a disk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bend {
    /// Angle the line turns through here, rad (≥ 0).
    pub wrap_rad: f64,
    /// Length of line between here and its anchor on the end disk, m: the line slides here by
    /// as much as this length changes (shortening = pulled towards the unit).
    pub distal_m: f64,
}

/// A line's bends for the given disk poses, and how many of them are joints of the central
/// tube (they come first).
#[derive(Debug, Clone, PartialEq)]
pub struct PathBends {
    pub bends: Vec<Bend>,
    pub tube_joints: usize,
}

impl PathBends {
    /// Index of the tension that piece j (0-based, bottom to top) carries, in
    /// [`tensions_n`]'s output.
    pub fn piece(&self, j: usize) -> usize {
        self.tube_joints + j
    }
}

/// The angle between two unit vectors, rad, accurate near 0 and π.
fn angle_rad(a: &Vec3, b: &Vec3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

fn axis(pose: &Iso3) -> Vec3 {
    pose.rotation * Vec3::z()
}

impl ActuatorPath {
    /// The bends of the path, proximal to distal, for the given disk poses.
    pub fn bends(&self, layout: &Layout, poses: &[Iso3]) -> PathBends {
        let pieces: Vec<(Vec3, f64)> = self
            .pieces(layout, poses)
            .map(|(lower, a, upper, b)| chord(poses, lower, a, upper, b))
            .collect();
        let total: f64 = pieces.iter().map(|(_, l)| l).sum();
        let mut bends = Vec::with_capacity(pieces.len() + self.tube_exit.unwrap_or(0));
        let first = self.disks[0];
        let tube_joints = match self.tube_exit {
            Some(exit) => {
                for g in 1..=exit {
                    bends.push(Bend {
                        wrap_rad: angle_rad(&axis(&poses[g - 1]), &axis(&poses[g])),
                        distal_m: total,
                    });
                }
                exit
            }
            None => 0,
        };
        // Out of the base's hole (or the tube) into the first piece.
        bends.push(Bend {
            wrap_rad: angle_rad(&axis(&poses[first]), &pieces[0].0),
            distal_m: total,
        });
        let mut distal = total;
        for (j, w) in pieces.windows(2).enumerate() {
            let z = axis(&poses[self.disks[j + 1]]);
            distal -= w[0].1;
            bends.push(Bend {
                wrap_rad: angle_rad(&w[0].0, &z) + angle_rad(&z, &w[1].0),
                distal_m: distal,
            });
        }
        PathBends { bends, tube_joints }
    }
}

/// A line with friction in the simulator: its coefficients, its state and the tension after
/// each of its bends at the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionLine {
    pub coefficients: LineCoefficients,
    pub state: FrictionState,
    pub after_n: Vec<f64>,
}

impl FrictionLine {
    /// The line of `path` with these coefficients, or `None` for an ideal line (which keeps the
    /// ideal line's arithmetic exactly).
    pub fn new(path: &ActuatorPath, coefficients: LineCoefficients) -> Option<Self> {
        if coefficients.is_ideal() {
            return None;
        }
        let bends = path.tube_exit.unwrap_or(0) + path.disks.len() - 1;
        Some(Self {
            coefficients,
            state: FrictionState::new(bends),
            after_n: Vec::new(),
        })
    }
}

/// A line's friction state between steps.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionState {
    /// Dahl's presliding state of every bend, in [−1, 1]: +1 once the line has slid towards the
    /// unit (is being pulled in) by several presliding lengths, −1 paid out, between while it
    /// turns round. It starts at 0 (no friction before the line has moved).
    pub direction: Vec<f64>,
    /// Each bend's distal length at the previous step, m.
    previous_m: Option<Vec<f64>>,
}

impl FrictionState {
    pub fn new(bends: usize) -> Self {
        Self {
            direction: vec![0.0; bends],
            previous_m: None,
        }
    }

    /// Advances the presliding states by how far the line slid at each bend since the last
    /// call; returns each bend's sliding speed over the step, m/s (> 0: pulled in).
    ///
    /// The state follows ds = (dx − |dx|·s)/x_s (Dahl's model with the friction force
    /// normalised), integrated exactly for the step's dx: s → σ + (s − σ)·e^(−|dx|/x_s),
    /// σ = sign(dx). It never leaves [−1, 1], whatever the step.
    pub fn slide(&mut self, bends: &[Bend], presliding_m: f64, dt_s: f64) -> Vec<f64> {
        let now: Vec<f64> = bends.iter().map(|b| b.distal_m).collect();
        let speeds = match &self.previous_m {
            Some(prev) => now
                .iter()
                .zip(prev)
                .zip(&mut self.direction)
                .map(|((n, p), s)| {
                    let dx = p - n;
                    if dx != 0.0 {
                        let sigma = dx.signum();
                        *s = sigma + (*s - sigma) * (-dx.abs() / presliding_m).exp();
                    }
                    dx / dt_s
                })
                .collect(),
            None => vec![0.0; bends.len()],
        };
        self.previous_m = Some(now);
        speeds
    }
}

/// The tension across one bend: the capstan law on |T| against the sliding (presliding state
/// `direction`), then the viscous drag c·v, which lowers the tension distally while the line is
/// pulled in (v > 0). A pull-only line goes slack rather than push.
pub fn across_bend(
    tension_n: f64,
    wrap_rad: f64,
    direction: f64,
    speed_m_s: f64,
    c: &LineCoefficients,
    pull_only: bool,
) -> f64 {
    // dT/dβ = −μ·|T|·s: for T > 0 the factor is e^(−μβs), for T < 0 (a pushed backbone) it is
    // e^(+μβs), so friction always takes from the force it opposes and T never changes sign.
    let coulomb = tension_n * (-c.coulomb * wrap_rad * direction * tension_n.signum()).exp();
    let t = coulomb - c.viscous_n_s_m * speed_m_s;
    if pull_only {
        t.max(0.0)
    } else {
        t
    }
}

/// The tension after every bend, from the tension `unit_n` that the actuation unit applies at
/// the line's proximal end.
pub fn tensions_n(
    unit_n: f64,
    bends: &[Bend],
    direction: &[f64],
    speeds_m_s: &[f64],
    c: &LineCoefficients,
    pull_only: bool,
) -> Vec<f64> {
    let mut t = unit_n;
    bends
        .iter()
        .zip(direction)
        .zip(speeds_m_s)
        .map(|((b, s), v)| {
            t = across_bend(t, b.wrap_rad, *s, *v, c, pull_only);
            t
        })
        .collect()
}

/// The forces a line puts on the disks, (global disk, force, point), all in world coordinates,
/// given the tension after each of its bends (`after`, see [`tensions_n`]) and `unit_n` at the
/// unit. Piece j carries its own tension: +T_j·u_j at the top hole of its lower disk, −T_j·u_j
/// at the bottom hole of its upper disk, so a disk between pieces j and j + 1 takes
/// T_(j+1)·u_(j+1) − T_j·u_j, the normal force of the bend and the friction along it. Where the
/// line leaves the central tube, it pulls the exit disk down the tube with the tension it has
/// there; at each joint of the tube the friction (the tension's change, along the mean of the
/// two disk axes) acts on the upper disk at the joint. The tube's normal forces are left out as
/// for an ideal line (docs/physics.md).
pub fn line_loads(
    path: &ActuatorPath,
    layout: &Layout,
    poses: &[Iso3],
    bends: &PathBends,
    unit_n: f64,
    after: &[f64],
) -> Vec<(usize, Vec3, Vec3)> {
    let mut loads = Vec::new();
    for (j, (lower, a_pt, upper, b_pt)) in path.pieces(layout, poses).enumerate() {
        let tension = after[bends.piece(j)];
        let (u, _) = chord(poses, lower, a_pt, upper, b_pt);
        loads.push((lower, tension * u, a_pt));
        loads.push((upper, -tension * u, b_pt));
    }
    if let Some(exit) = path.tube_exit {
        let in_tube = if exit == 0 { unit_n } else { after[exit - 1] };
        let down = poses[exit].rotation * Vec3::z();
        loads.push((exit, -in_tube * down, poses[exit].translation.vector));
        for g in 1..=exit {
            let before = if g == 1 { unit_n } else { after[g - 2] };
            let drop = after[g - 1] - before;
            let along = 0.5 * (axis(&poses[g - 1]) + axis(&poses[g]));
            let joint = poses[g - 1] * nalgebra::Point3::new(0.0, 0.0, 0.5 * layout.pitch_m[g]);
            loads.push((g, drop * along, joint.coords));
        }
    }
    loads
}

#[cfg(test)]
mod tests;
