//! A touching disk's stationarity against a soft obstacle: the disk sinks into it in
//! proportion to the force it pushes with, at a compliance the method does not know
//! (docs/methods.md, "`beam`", "A soft obstacle").

use super::point_load_fit::along_normal;
use super::stationarity_cost;
use crate::math::{Mat3, Vec3};

/// [`stationarity_cost`] for an obstacle of unknown compliance a ≥ 0 (m/N), prior half-normal
/// of scale `compliance_m_per_n`: the disk's distance along the unit `normal` (the way it was
/// moving) is n·y_i = c + a g_i + e_i, g_i = −n·F_i the push of the obstacle's force F_i
/// against that motion, e_i of variance nᵀC_i n + s² (s = `slack_m`). The plane c is fitted, as
/// in the rigid cost; a is integrated out:
///
/// cost = ½ (S_dd − S_dg²/P) + ½ ln(σ² P) − ln 2Φ(S_dg/√P), P = S_gg + 1/σ²,
///
/// with S the weighted sums of the centred d and g (σ = `compliance_m_per_n`; Φ the standard
/// normal's distribution). At σ = 0 it is the rigid cost; a disk that moves back as the force
/// grows gains nothing from the compliance. `positions`, `forces_n` and `normal` are in one
/// frame the obstacle does not move in, `forces_n` the force on the disk at each position.
///
/// # Examples
/// A disk sinking 5 mm/N as the force grows from 0 to 1 N costs little at that compliance,
/// and the whole sinking as a rigid contact.
/// ```
/// use axode::kinematics::{soft_stationarity_cost, stationarity_cost};
/// use axode::math::{Mat3, Vec3};
/// let cov = Mat3::identity() * 1e-8;
/// let forces: Vec<Vec3> = (0..5).map(|i| Vec3::new(-0.25 * i as f64, 0.0, 0.0)).collect();
/// let ys: Vec<_> = forces.iter().map(|f| (Vec3::new(-5e-3 * f.x, 0.0, 0.0), cov)).collect();
/// let soft = soft_stationarity_cost(&ys, &forces, &Vec3::x(), 0.0, 5e-3);
/// let rigid = stationarity_cost(&ys, &Vec3::x(), 0.0);
/// assert!(soft < 5.0 && rigid > 700.0, "{soft} {rigid}");
/// ```
pub fn soft_stationarity_cost(
    positions: &[(Vec3, Mat3)],
    forces_n: &[Vec3],
    normal: &Vec3,
    slack_m: f64,
    compliance_m_per_n: f64,
) -> f64 {
    if compliance_m_per_n <= 0.0 || positions.len() != forces_n.len() {
        return stationarity_cost(positions, normal, slack_m);
    }
    let Some((along, weight)) = along_normal(positions, normal, slack_m) else {
        return 0.0;
    };
    let terms: Vec<(f64, f64, f64)> = along
        .iter()
        .zip(forces_n)
        .map(|((d, w), f)| (*d, -normal.dot(f), *w))
        .collect();
    let d_mean = terms.iter().map(|(d, _, w)| d * w).sum::<f64>() / weight;
    let g_mean = terms.iter().map(|(_, g, w)| g * w).sum::<f64>() / weight;
    let (mut s_dd, mut s_dg, mut s_gg) = (0.0, 0.0, 0.0);
    for (d, g, w) in &terms {
        let (d, g) = (d - d_mean, g - g_mean);
        s_dd += w * d * d;
        s_dg += w * d * g;
        s_gg += w * g * g;
    }
    let var = compliance_m_per_n * compliance_m_per_n;
    let p = s_gg + 1.0 / var;
    0.5 * (s_dd - s_dg * s_dg / p) + 0.5 * (var * p).ln()
        - std::f64::consts::LN_2
        - ln_normal_cdf(s_dg / p.sqrt())
}

/// ln Φ(x), the standard normal distribution, accurate far into the lower tail.
fn ln_normal_cdf(x: f64) -> f64 {
    if x > -30.0 {
        (0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)).ln()
    } else {
        // Φ(x) ≈ φ(x)/(−x) (1 − 1/x²) below −30, to 1e-6 relative.
        -0.5 * x * x - (-x).ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            + (1.0 - 1.0 / (x * x)).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cost by quadrature over a ≥ 0 of the half-normal prior times the likelihood, the
    /// plane fitted for each a (the route the closed form integrates).
    fn by_quadrature(ys: &[(Vec3, Mat3)], fs: &[Vec3], n: &Vec3, s: f64, sigma: f64) -> f64 {
        let steps = 200_000;
        let top = 12.0 * sigma;
        let da = top / steps as f64;
        let mut sum = 0.0;
        for k in 0..steps {
            let a = (k as f64 + 0.5) * da;
            // Shifting each position back by its sinking leaves a rigid contact.
            let shifted: Vec<_> = ys
                .iter()
                .zip(fs)
                .map(|((y, c), f)| (y - n * (a * -n.dot(f)), *c))
                .collect();
            let rigid = stationarity_cost(&shifted, n, s);
            let prior = 2.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt())
                * (-0.5 * a * a / (sigma * sigma)).exp();
            sum += prior * (-rigid).exp() * da;
        }
        -sum.ln()
    }

    fn case(sinking_m_per_n: f64, jitter_m: f64) -> (Vec<(Vec3, Mat3)>, Vec<Vec3>) {
        let cov = Mat3::identity() * 1e-8;
        let forces: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new(-0.2 * i as f64, 0.05 * i as f64, 0.0))
            .collect();
        let ys = forces
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let wobble = jitter_m * if i % 2 == 0 { 1.0 } else { -1.0 };
                (
                    Vec3::new(sinking_m_per_n * -f.x + wobble, 3e-3 * i as f64, 0.0),
                    cov,
                )
            })
            .collect();
        (ys, forces)
    }

    #[test]
    fn the_closed_form_is_the_integral_over_the_compliance() {
        for (sink, jitter, sigma) in [
            (5e-3, 2e-4, 5e-3),
            (1e-3, 1e-4, 5e-3),
            (0.0, 2e-4, 2e-3),
            (-2e-3, 1e-4, 5e-3),
        ] {
            let (ys, fs) = case(sink, jitter);
            let closed = soft_stationarity_cost(&ys, &fs, &Vec3::x(), 1e-4, sigma);
            let numeric = by_quadrature(&ys, &fs, &Vec3::x(), 1e-4, sigma);
            assert!(
                (closed - numeric).abs() < 1e-3 * (1.0 + numeric.abs()),
                "sink {sink}: {closed} against {numeric}"
            );
        }
    }

    #[test]
    fn no_compliance_is_the_rigid_cost_and_a_tiny_one_tends_to_it() {
        let (ys, fs) = case(5e-3, 2e-4);
        let rigid = stationarity_cost(&ys, &Vec3::x(), 1e-4);
        assert_eq!(
            soft_stationarity_cost(&ys, &fs, &Vec3::x(), 1e-4, 0.0),
            rigid
        );
        let tiny = soft_stationarity_cost(&ys, &fs, &Vec3::x(), 1e-4, 1e-9);
        assert!((tiny - rigid).abs() < 1e-6 * rigid, "{tiny} {rigid}");
    }

    #[test]
    fn a_disk_that_backs_away_as_the_force_grows_gains_nothing() {
        let (ys, fs) = case(-5e-3, 1e-4);
        let rigid = stationarity_cost(&ys, &Vec3::x(), 1e-4);
        let soft = soft_stationarity_cost(&ys, &fs, &Vec3::x(), 1e-4, 5e-3);
        assert!(soft >= rigid, "{soft} {rigid}");
    }

    #[test]
    fn the_lower_tail_is_continuous_where_the_asymptote_takes_over() {
        let below = ln_normal_cdf(-30.0 - 1e-9);
        let above = ln_normal_cdf(-30.0 + 1e-9);
        assert!(
            (below - above).abs() < 1e-5 * above.abs(),
            "{below} {above}"
        );
        assert!((ln_normal_cdf(0.0) - 0.5f64.ln()).abs() < 1e-15);
    }
}
