//! Which point force at a candidate disk explains a segment's sensed end-disk pose, and where
//! that puts the disk: the regularised least-squares fit the `beam` localizer scores its
//! hypotheses with (docs/methods.md "`beam`").
//!
//! Unknowns x: the force F on disk j (in {B_k}) and how far the segment's total bending is from
//! the commanded one (the servo's lag and the lines' stretch, ΔB). Residuals, each over its
//! scale: the end disk's position and the tilt of its axis against the sensed pose, and priors
//! F/σ_F and ΔB/σ_B. The cost is half the residuals' sum of squares at the minimum, found by
//! Levenberg–Marquardt with forward-difference Jacobians (five unknowns). Linearised there, x
//! has covariance (JᵀJ)⁻¹, and the disk's fitted position p_j(x) has G(JᵀJ)⁻¹Gᵀ, G = ∂p_j/∂x:
//! how well this one pose says where the disk is.

use super::{BeamSegment, Bend, PointLoad};
use crate::math::{Iso3, Mat3, Vec3};
use nalgebra::{DMatrix, DVector};

/// The scales of the fit's residuals: what one unit of cost is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitScales {
    /// Of the end disk's position, m.
    pub position_m: f64,
    /// Of the end disk's axis, rad.
    pub angle_rad: f64,
    /// Prior on ΔB, rad.
    pub bend_rad: f64,
    /// Prior on each component of F, N.
    pub force_n: f64,
}

/// The best explanation of one sensed pose under one hypothesis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoadFit {
    /// The fitted force on the disk, N, in {B_k} (zero for the no-contact hypothesis).
    pub force_in_b: Vec3,
    /// The fitted total bending (commanded + ΔB).
    pub bend: Bend,
    /// Half the sum of the squared scaled residuals.
    pub cost: f64,
    /// The hypothesis's disk on the fitted shape, in {B_k}, m (the end disk without one).
    pub disk_in_b: Vec3,
    /// Its covariance, m².
    pub disk_cov_in_b: Mat3,
    /// The hypothesis's log evidence from this pose, −cost − ½ ln det JᵀJ (Laplace's
    /// approximation, exact for a linear model; up to a constant that every hypothesis shares,
    /// since each unknown's prior is a unit normal in the scaled unknowns).
    pub log_evidence: f64,
}

const MAX_STEPS: usize = 30;
const FD_STEP: f64 = 1e-6;

impl BeamSegment {
    /// The least-cost force on `disk` (or none, `disk = None`) and total bending that put the
    /// end disk where it was sensed, `end_in_b` in {B_k}, when the lines command `commanded`.
    pub fn fit_point_load(
        &self,
        end_in_b: &Iso3,
        commanded: Bend,
        disk: Option<usize>,
        scales: &FitScales,
    ) -> PointLoadFit {
        let n_x = if disk.is_some() { 5 } else { 2 };
        let unpack = |x: &DVector<f64>| -> (Bend, Option<PointLoad>) {
            let bend = Bend {
                x: commanded.x + x[0] * scales.bend_rad,
                y: commanded.y + x[1] * scales.bend_rad,
            };
            let load = disk.map(|j| PointLoad {
                disk: j,
                force_in_b: Vec3::new(x[2], x[3], x[4]) * scales.force_n,
            });
            (bend, load)
        };
        let watched = disk.unwrap_or(self.gaps);
        // The residuals and the watched disk's position.
        let eval = |x: &DVector<f64>| -> (DVector<f64>, Vec3) {
            let (bend, load) = unpack(x);
            let shape = self.shape(bend, load.as_ref());
            let end = shape.disks_in_b[self.gaps];
            let dp = (end.translation.vector - end_in_b.translation.vector) / scales.position_m;
            let tilt = (end_in_b.rotation.inverse() * end.rotation).scaled_axis();
            let mut r = DVector::zeros(n_x + 5);
            r.rows_mut(0, n_x).copy_from(x);
            r.fixed_rows_mut::<3>(n_x).copy_from(&dp);
            r[n_x + 3] = tilt.x / scales.angle_rad;
            r[n_x + 4] = tilt.y / scales.angle_rad;
            (r, shape.disks_in_b[watched].translation.vector)
        };
        let jacobians = |x: &DVector<f64>, r: &DVector<f64>, p: &Vec3| {
            let mut jac = DMatrix::zeros(r.len(), n_x);
            let mut g = DMatrix::zeros(3, n_x);
            for c in 0..n_x {
                let mut xc = x.clone();
                xc[c] += FD_STEP;
                let (rc, pc) = eval(&xc);
                jac.set_column(c, &((rc - r) / FD_STEP));
                g.set_column(c, &((pc - p) / FD_STEP));
            }
            (jac, g)
        };
        let mut x = DVector::zeros(n_x);
        let (mut r, mut p) = eval(&x);
        let mut cost = 0.5 * r.norm_squared();
        let mut lambda = 1e-3;
        for _ in 0..MAX_STEPS {
            let (jac, _) = jacobians(&x, &r, &p);
            let jtj = jac.transpose() * &jac;
            let jtr = jac.transpose() * &r;
            let mut improved = false;
            for _ in 0..8 {
                let mut a = jtj.clone();
                for d in 0..n_x {
                    a[(d, d)] += lambda * (1.0 + jtj[(d, d)]);
                }
                let Some(step) = a.lu().solve(&(-&jtr)) else {
                    lambda *= 10.0;
                    continue;
                };
                let x_new = &x + &step;
                let (r_new, p_new) = eval(&x_new);
                let cost_new = 0.5 * r_new.norm_squared();
                if cost_new < cost {
                    let gain = cost - cost_new;
                    (x, r, p, cost) = (x_new, r_new, p_new, cost_new);
                    lambda = (lambda * 0.3).max(1e-9);
                    improved = gain > 1e-10 * cost.max(1e-12);
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        // The priors make JᵀJ ≥ I, so it is always invertible and its determinant ≥ 1.
        let (jac, g) = jacobians(&x, &r, &p);
        let jtj = jac.transpose() * &jac;
        let half_log_det = 0.5 * jtj.determinant().max(1.0).ln();
        let cov_x = jtj
            .try_inverse()
            .unwrap_or_else(|| DMatrix::identity(n_x, n_x));
        let cov_p = &g * cov_x * g.transpose();
        let (bend, load) = unpack(&x);
        PointLoadFit {
            force_in_b: load.map_or(Vec3::zeros(), |l| l.force_in_b),
            bend,
            cost,
            disk_in_b: p,
            disk_cov_in_b: Mat3::from_fn(|i, j| cov_p[(i, j)]),
            log_evidence: -cost - half_log_det,
        }
    }
}

/// How far a disk's fitted positions over time are from one plane through the contact, across
/// the way the disk was moving (unit `normal`; it may slide along the plane): half the weighted
/// sum Σ_i (n·y_i − c)²/(nᵀC_i n + s²) of each fit's distance from the best plane c, with the
/// fit's own variance along n and the slack `slack_m` the disk may roll or sink into the obstacle
/// by. `positions` are (y_i, C_i), all in a frame the obstacle does not move in (the robot's
/// base), as is `normal`.
///
/// # Examples
/// Two positions 2 mm apart along the normal, each known to 1 mm: the plane is between them.
/// ```
/// use axode::kinematics::stationarity_cost;
/// use axode::math::{Mat3, Vec3};
/// let cov = Mat3::identity() * 1e-6;
/// let ys = [(Vec3::zeros(), cov), (Vec3::new(2e-3, 5e-3, 0.0), cov)];
/// let cost = stationarity_cost(&ys, &Vec3::x(), 0.0);
/// assert!((cost - 1.0).abs() < 1e-9);
/// ```
pub fn stationarity_cost(positions: &[(Vec3, Mat3)], normal: &Vec3, slack_m: f64) -> f64 {
    let Some((along, weight)) = along_normal(positions, normal, slack_m) else {
        return 0.0;
    };
    let plane = along.iter().map(|(d, w)| d * w).sum::<f64>() / weight;
    0.5 * along
        .iter()
        .map(|(d, w)| w * (d - plane).powi(2))
        .sum::<f64>()
}

/// Each position's distance along the unit `normal` and its weight 1/(nᵀCn + s²), and the
/// weights' sum; `None` where the sum is not a positive number (nothing to weigh).
pub(super) fn along_normal(
    positions: &[(Vec3, Mat3)],
    normal: &Vec3,
    slack_m: f64,
) -> Option<(Vec<(f64, f64)>, f64)> {
    let along: Vec<(f64, f64)> = positions
        .iter()
        .map(|(y, c)| {
            (
                normal.dot(y),
                1.0 / (normal.dot(&(c * normal)) + slack_m * slack_m),
            )
        })
        .collect();
    let weight: f64 = along.iter().map(|(_, w)| w).sum();
    (weight > 0.0 && weight.is_finite()).then_some((along, weight))
}
