//! The actuation lines' forces along their paths when they rub where they slide through the
//! disks and the proximal segments' central tube: the capstan law on the constant-curvature
//! model, for a method that knows the robot file's friction coefficients and the commanded
//! motion (`kastner`'s `line_friction`, docs/methods.md).
//!
//! A line runs from its unit to its end disk in pieces, one per gap of each segment it crosses
//! (from segment 1 for offset routing; for central routing only its own segment's, after the
//! tube). On the model every gap of segment m bends by α_m = (θ0 − θ_Lm)/N_m and every piece
//! runs along the axis halfway between its two disks, so a line turns through |α_m|/2 into a
//! segment's first piece, |α_m| at each disk inside the segment, |α_(m−1)|/2 + |α_m|/2 from one
//! segment into the next, and |α_m| at each of a proximal segment's N_m tube joints. Across a
//! bend F_out = F_in·exp(−μβ·s·sign F_in) − c·v (Euler–Eytelwein, with the viscous drag of
//! the disk the line slides through), s the bend's presliding state (Dahl: +1 when the line has
//! been sliding towards the unit, −1 paid out, following the sliding distance over
//! `presliding_m`), v the speed the command slides it at; a pull-only line cannot push.
//!
//! Line a's length in segment m changes as q_am = r_a(θ_Lm − θ0)cos(δ_m + φ_a) (eq 13 with the
//! line's own radius and hole angle, also in a proximal segment it crosses by offset routing;
//! their sum is eq 16's row), shared equally by the segment's N_m pieces. A bend slides by the
//! change of the line beyond it. The lines do work −Σ_p T_p δℓ_p, so their generalized force on
//! ψ enters the residual as Σ_p T_p ∂ℓ_p/∂ψ, which is J_qψᵀτ when every piece carries the
//! unit's τ (μ = 0, tested).
//!
//! The tube's own loads (the friction at its joints, along the mean of each joint's disk axes,
//! and the exit pull down the exit disk's axis, as the simulator applies them) are left out:
//! modelled, they made segment 1's free-motion residual five times larger on calibration seeds
//! (docs/methods.md, `kastner`).

use crate::math::THETA_0;
use crate::robot::{Drive, Robot, Routing};
use crate::sample::{Psi, PsiDot};
use nalgebra::DVector;

/// Steps of the straight-to-first-command ramp that sets the presliding states.
const HOMING_STEPS: usize = 32;

/// One line's path and the presliding state of each of its bends.
#[derive(Debug, Clone)]
struct Route {
    /// The segment (0-based) whose end disk the line is fixed to.
    owner: usize,
    /// The first segment in which the line has pieces (0 for offset routing, `owner` for
    /// central routing, where it crosses the proximal segments in the tube).
    first: usize,
    radius_m: f64,
    angle_rad: f64,
    mu: f64,
    viscous_n_s_m: f64,
    pull_only: bool,
    /// Dahl state of each bend, from the unit (tube joints first).
    states: Vec<f64>,
}

/// A bend of a line at a commanded ψ.
#[derive(Debug, Clone, Copy)]
struct Bend {
    wrap_rad: f64,
    /// The bend slides by −(f·Δq_am + Σ_(m'>m) Δq_am'): `segment` = m, `fraction` = f.
    segment: usize,
    fraction: f64,
    /// The piece the line enters past the bend lies in `segment` (false: a tube joint).
    feeds_piece: bool,
}

/// The friction state of every actuation line, in `jacobian_q_psi`'s row order, moved along by
/// the commanded ψ.
#[derive(Debug, Clone)]
pub struct CapstanLines {
    routes: Vec<Route>,
    presliding_m: f64,
    /// Each line's lengths q_am (segments `first..=owner`) at the last commanded ψ.
    last: Option<Vec<Vec<f64>>>,
}

impl CapstanLines {
    /// The lines of `robot` with its files' μ and c per segment (each line its own segment's,
    /// in the holes and tube of the proximal ones too), every presliding state 0.
    pub fn new(robot: &Robot, presliding_m: f64) -> Self {
        let mut routes = Vec::new();
        for (k, seg) in robot.segments.iter().enumerate() {
            let a = &seg.actuation;
            let n_bends = |first: usize| -> usize {
                let tube: usize = if first == k {
                    robot.segments[..k].iter().map(|s| s.disks).sum()
                } else {
                    0
                };
                tube + robot.segments[first..=k]
                    .iter()
                    .map(|s| s.disks)
                    .sum::<usize>()
            };
            let first = if a.routing == Routing::Offset { 0 } else { k };
            for i in 0..a.count {
                routes.push(Route {
                    owner: k,
                    first,
                    radius_m: a.pitch_radius_m,
                    angle_rad: a.angle_rad(i),
                    mu: a.line_friction,
                    viscous_n_s_m: a.line_viscous_n_s_m,
                    pull_only: a.drive == Drive::PullOnly,
                    states: vec![0.0; n_bends(first)],
                });
            }
        }
        Self {
            routes,
            presliding_m: presliding_m.max(1e-12),
            last: None,
        }
    }

    /// Slides every line as the command moves from the last commanded ψ to `psi`. The first
    /// call brings the lines there from straight (a robot reaches its first command from its
    /// straight home pose, as axode's pre-roll brings it), in small steps of the pre-roll ramp.
    pub fn slide_to(&mut self, robot: &Robot, psi: &[Psi]) {
        if self.last.is_none() {
            let straight = crate::kinematics::preroll_psi(psi, 0.0, 1.0);
            self.last = Some(self.portions(&straight));
            for step in 1..HOMING_STEPS {
                let on_the_way =
                    crate::kinematics::preroll_psi(psi, step as f64, HOMING_STEPS as f64);
                self.slide_once(robot, &on_the_way);
            }
        }
        self.slide_once(robot, psi);
    }

    fn slide_once(&mut self, robot: &Robot, psi: &[Psi]) {
        let now = self.portions(psi);
        let last = self
            .last
            .replace(now.clone())
            .unwrap_or_else(|| now.clone());
        let x_s = self.presliding_m;
        for ((route, q_now), q_last) in self.routes.iter_mut().zip(&now).zip(&last) {
            let dq: Vec<f64> = q_now.iter().zip(q_last).map(|(a, b)| a - b).collect();
            let slides: Vec<f64> = bends(robot, route, psi)
                .iter()
                .map(|bend| -beyond(route, bend, &dq))
                .collect();
            for (dx, s) in slides.into_iter().zip(route.states.iter_mut()) {
                if dx != 0.0 {
                    let sigma = dx.signum();
                    *s = sigma + (*s - sigma) * (-dx.abs() / x_s).exp();
                }
            }
        }
    }

    /// Each line's lengths q_am in the segments it has pieces in.
    fn portions(&self, psi: &[Psi]) -> Vec<Vec<f64>> {
        self.routes
            .iter()
            .map(|r| (r.first..=r.owner).map(|m| portion_m(r, psi[m])).collect())
            .collect()
    }

    /// What the lines add to the contact residual, the negative of their generalized force
    /// on ψ (2 entries per segment, N·m/rad): Σ_p T_p ∂ℓ_p/∂ψ over the pieces, with the unit
    /// tensions `tension_n` (row order of `jacobian_q_psi`) passed along every path by the
    /// current presliding states and the commanded rates `psi_dot`.
    pub fn generalized_force(
        &self,
        robot: &Robot,
        psi: &[Psi],
        psi_dot: &[PsiDot],
        tension_n: &[f64],
    ) -> DVector<f64> {
        let mut g = DVector::zeros(2 * robot.n_segments());
        for (route, &t0) in self.routes.iter().zip(tension_n) {
            let rates: Vec<f64> = (route.first..=route.owner)
                .map(|m| {
                    let (d_theta, d_delta) = portion_gradient(route, psi[m]);
                    d_theta * psi_dot[m].theta_l_dot + d_delta * psi_dot[m].delta_dot
                })
                .collect();
            let mut f = t0;
            for (bend, &s) in bends(robot, route, psi).iter().zip(&route.states) {
                let v = -beyond(route, bend, &rates);
                f = f * (-route.mu * bend.wrap_rad * s * f.signum()).exp()
                    - route.viscous_n_s_m * v;
                if route.pull_only {
                    f = f.max(0.0);
                }
                if !bend.feeds_piece {
                    continue;
                }
                let m = bend.segment;
                let share = f / robot.segments[m].disks as f64;
                let (d_theta, d_delta) = portion_gradient(route, psi[m]);
                g[2 * m] += share * d_theta;
                g[2 * m + 1] += share * d_delta;
            }
        }
        g
    }
}

/// q_am: the line's length change in segment m from straight, m.
fn portion_m(route: &Route, psi: Psi) -> f64 {
    route.radius_m * (psi.theta_l - THETA_0) * (psi.delta + route.angle_rad).cos()
}

/// (∂q_am/∂θ_Lm, ∂q_am/∂δ_m).
fn portion_gradient(route: &Route, psi: Psi) -> (f64, f64) {
    let angle = psi.delta + route.angle_rad;
    (
        route.radius_m * angle.cos(),
        -route.radius_m * (psi.theta_l - THETA_0) * angle.sin(),
    )
}

/// How much of the change `dq` (per segment `first..=owner`) lies beyond the bend.
fn beyond(route: &Route, bend: &Bend, dq: &[f64]) -> f64 {
    let i = bend.segment - route.first;
    bend.fraction * dq[i] + dq[i + 1..].iter().sum::<f64>()
}

/// The line's bends at ψ, from the unit: the tube joints of the proximal segments (central
/// routing), then the bend before each piece.
fn bends(robot: &Robot, route: &Route, psi: &[Psi]) -> Vec<Bend> {
    let alpha = |m: usize| ((THETA_0 - psi[m].theta_l) / robot.segments[m].disks as f64).abs();
    let mut out = Vec::with_capacity(route.states.len());
    if route.first == route.owner {
        for m in 0..route.owner {
            for _ in 0..robot.segments[m].disks {
                out.push(Bend {
                    wrap_rad: alpha(m),
                    segment: route.owner,
                    fraction: 1.0,
                    feeds_piece: false,
                });
            }
        }
    }
    for m in route.first..=route.owner {
        let n = robot.segments[m].disks;
        for p in 1..=n {
            let wrap_rad = if p == 1 {
                alpha(m) / 2.0
                    + if m > route.first {
                        alpha(m - 1) / 2.0
                    } else {
                        0.0
                    }
            } else {
                alpha(m)
            };
            out.push(Bend {
                wrap_rad,
                segment: m,
                fraction: (n - p + 1) as f64 / n as f64,
                feeds_piece: true,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests;
