//! Sliding power sums of a least-squares polynomial fit: Σ uᵏ and Σ uⁱ·x, updated by one
//! sample in and one out, so that a fit over a sliding window costs O(order²) per sample instead
//! of O(window · order²).
//!
//! The sums are kept about a fixed time origin (u = (t − t₀)/W); a fit at u_e shifts them to
//! s = u − u_e by the binomial theorem, which in exact arithmetic is the fit in s the refit
//! computes, and solves the normal equations (VᵀV)c = VᵀX in that basis, where VᵀV (at most
//! 5 × 5) is well conditioned for |s| ≤ 1. Every add and remove rounds: the owner rebuilds the
//! sums from its samples periodically, so the error stays that of one window's worth of
//! updates, however long the stream.

/// Values fitted per sample: a position and a rotation vector.
pub const CHANNELS: usize = 6;

/// The largest polynomial order.
const MAX_ORDER: usize = 4;

/// C(k, m) for k ≤ 2·[`MAX_ORDER`].
const BINOMIAL: [[f64; 2 * MAX_ORDER + 1]; 2 * MAX_ORDER + 1] = binomials();

const fn binomials() -> [[f64; 2 * MAX_ORDER + 1]; 2 * MAX_ORDER + 1] {
    let mut c = [[0.0; 2 * MAX_ORDER + 1]; 2 * MAX_ORDER + 1];
    let mut k = 0;
    while k <= 2 * MAX_ORDER {
        c[k][0] = 1.0;
        let mut m = 1;
        while m <= k {
            c[k][m] = c[k - 1][m - 1] + c[k - 1][m];
            m += 1;
        }
        k += 1;
    }
    c
}

/// Σ uᵏ (k ≤ 2·order) and Σ uⁱ·x_c (i ≤ order) over the samples added and not removed.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerSums {
    order: usize,
    moments: [f64; 2 * MAX_ORDER + 1],
    weighted: [[f64; CHANNELS]; MAX_ORDER + 1],
}

/// A fitted polynomial's value and its derivative with respect to u at the evaluation point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitAt {
    pub value: [f64; CHANNELS],
    pub derivative: [f64; CHANNELS],
}

impl PowerSums {
    /// Empty sums for a fit of `order` (1 to 4; larger orders are clamped to 4).
    pub fn new(order: usize) -> Self {
        Self {
            order: order.clamp(1, MAX_ORDER),
            moments: [0.0; 2 * MAX_ORDER + 1],
            weighted: [[0.0; CHANNELS]; MAX_ORDER + 1],
        }
    }

    pub fn clear(&mut self) {
        *self = Self::new(self.order);
    }

    /// Adds the sample x at normalised time u.
    pub fn add(&mut self, u: f64, x: &[f64; CHANNELS]) {
        self.accumulate(u, x, 1.0);
    }

    /// Removes a sample added before (the same u and x).
    pub fn remove(&mut self, u: f64, x: &[f64; CHANNELS]) {
        self.accumulate(u, x, -1.0);
    }

    fn accumulate(&mut self, u: f64, x: &[f64; CHANNELS], sign: f64) {
        let mut power = sign;
        for k in 0..=2 * self.order {
            self.moments[k] += power;
            if k <= self.order {
                for (w, xc) in self.weighted[k].iter_mut().zip(x) {
                    *w += power * xc;
                }
            }
            power *= u;
        }
    }

    /// Whether every sum is finite (a sample with a NaN leaves its channel's sums NaN).
    pub fn is_finite(&self) -> bool {
        self.moments.iter().all(|m| m.is_finite())
            && self.weighted.iter().flatten().all(|w| w.is_finite())
    }

    /// The least-squares polynomial of the samples summed, at `u_e`; `None` when the normal
    /// equations are singular (fewer distinct instants than coefficients).
    pub fn fit_at(&self, u_e: f64) -> Option<FitAt> {
        let n = self.order + 1;
        // Σ sᵏ and Σ sⁱ·x with s = u − u_e: Σ_m C(k, m)·(−u_e)^(k−m)·Σ uᵐ.
        let mut power = [1.0; 2 * MAX_ORDER + 1];
        for k in 1..2 * n - 1 {
            power[k] = power[k - 1] * -u_e;
        }
        let mut moments = [0.0; 2 * MAX_ORDER + 1];
        for (k, out) in moments.iter_mut().enumerate().take(2 * n - 1) {
            *out = shifted(&power, k, |m| self.moments[m]);
        }
        let mut gram = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
        let mut rhs = [[0.0; CHANNELS]; MAX_ORDER + 1];
        for (i, (row, out)) in gram.iter_mut().zip(rhs.iter_mut()).enumerate().take(n) {
            row[..n].copy_from_slice(&moments[i..i + n]);
            for (c, value) in out.iter_mut().enumerate() {
                *value = shifted(&power, i, |m| self.weighted[m][c]);
            }
        }
        cholesky_solve(&mut gram, &mut rhs, n)?;
        Some(FitAt {
            value: rhs[0],
            derivative: rhs[1],
        })
    }
}

/// Σ_m C(k, m)·(−u_e)^(k−m)·sums(m), with `power[j]` = (−u_e)^j: the k-th sum about u_e.
fn shifted(power: &[f64], k: usize, sums: impl Fn(usize) -> f64) -> f64 {
    (0..=k)
        .map(|m| BINOMIAL[k][m] * power[k - m] * sums(m))
        .sum()
}

/// Solves `a·x = b` for the leading `n × n` block of a symmetric positive definite `a` in place
/// (`b` becomes x): `a = L·Lᵀ`, then forward and back substitution. `None` unless positive
/// definite. Written out for the fit's at most 5 × 5 system: the generic solver's setup cost
/// more than the fit.
fn cholesky_solve(
    a: &mut [[f64; MAX_ORDER + 1]; MAX_ORDER + 1],
    b: &mut [[f64; CHANNELS]; MAX_ORDER + 1],
    n: usize,
) -> Option<()> {
    // The reciprocals of L's diagonal: the substitutions multiply (a division costs several
    // multiplications, and there are 2·6·n of them).
    let mut inv_diag = [0.0; MAX_ORDER + 1];
    for j in 0..n {
        let d = a[j][j] - (0..j).map(|k| a[j][k] * a[j][k]).sum::<f64>();
        // Negated on purpose: a NaN pivot is not positive either.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > 0.0) {
            return None;
        }
        inv_diag[j] = 1.0 / d.sqrt();
        for i in j + 1..n {
            a[i][j] = (a[i][j] - (0..j).map(|k| a[i][k] * a[j][k]).sum::<f64>()) * inv_diag[j];
        }
    }
    #[allow(clippy::needless_range_loop)] // b's rows are read across channels
    for c in 0..CHANNELS {
        for i in 0..n {
            b[i][c] = (b[i][c] - (0..i).map(|k| a[i][k] * b[k][c]).sum::<f64>()) * inv_diag[i];
        }
        for i in (0..n).rev() {
            b[i][c] = (b[i][c] - (i + 1..n).map(|k| a[k][i] * b[k][c]).sum::<f64>()) * inv_diag[i];
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A direct least-squares fit by the SVD of the Vandermonde matrix in s = u − u_e: an
    /// independent route to the normal equations of shifted sums.
    fn direct(samples: &[(f64, [f64; CHANNELS])], order: usize, u_e: f64) -> FitAt {
        let n = order + 1;
        let v = DMatrix::from_fn(samples.len(), n, |r, c| (samples[r].0 - u_e).powi(c as i32));
        let x = DMatrix::from_fn(samples.len(), CHANNELS, |r, c| samples[r].1[c]);
        let coef = v.svd(true, true).solve(&x, 1e-14).unwrap();
        FitAt {
            value: std::array::from_fn(|c| coef[(0, c)]),
            derivative: std::array::from_fn(|c| coef[(1, c)]),
        }
    }

    fn close(a: &FitAt, b: &FitAt, tol: f64) -> bool {
        a.value
            .iter()
            .chain(&a.derivative)
            .zip(b.value.iter().chain(&b.derivative))
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
    }

    /// Pseudo-random values in [−1, 1) from a fixed linear congruential sequence.
    fn noise(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn a_polynomial_of_the_fit_order_is_recovered_exactly() {
        // x_c(u) = Σ a_ci uⁱ of order 2: value and derivative at u_e in closed form.
        let a = [[0.3, -1.0, 0.5], [2.0, 0.1, -0.7], [0.0, 0.0, 1.0]];
        let mut sums = PowerSums::new(2);
        for j in 0..40 {
            let u = -0.2 + j as f64 / 39.0 * 1.1;
            let x = std::array::from_fn(|c| {
                let k = &a[c % 3];
                k[0] + k[1] * u + k[2] * u * u
            });
            sums.add(u, &x);
        }
        let u_e = 0.9;
        let fit = sums.fit_at(u_e).unwrap();
        for c in 0..CHANNELS {
            let k = &a[c % 3];
            assert!((fit.value[c] - (k[0] + k[1] * u_e + k[2] * u_e * u_e)).abs() < 1e-12);
            assert!((fit.derivative[c] - (k[1] + 2.0 * k[2] * u_e)).abs() < 1e-11);
        }
    }

    #[test]
    fn sliding_sums_match_a_direct_fit_of_the_window_for_every_order() {
        // As the estimator uses them: a window of 1 in u, the origin moved to the newest
        // instant and the sums rebuilt every half window.
        let mut state = 7;
        for order in 1..=4 {
            let mut sums = PowerSums::new(order);
            let mut window: std::collections::VecDeque<(f64, [f64; CHANNELS])> = Default::default();
            let (mut t, mut origin) = (-1.0, -1.0);
            for step in 0..300 {
                // Irregular instants: 0.6 to 1.4 of a nominal 1/40.
                t += (1.0 + 0.4 * noise(&mut state)) / 40.0;
                let x = std::array::from_fn(|c| {
                    (t * (c as f64 + 1.0)).sin() + 0.01 * noise(&mut state)
                });
                window.push_back((t, x));
                if t - origin >= 0.5 {
                    origin = t;
                    sums.clear();
                    for (tj, xj) in &window {
                        sums.add(tj - origin, xj);
                    }
                } else {
                    sums.add(t - origin, &x);
                }
                while window.front().is_some_and(|f| f.0 < t - 1.0) {
                    let (tf, xf) = window.pop_front().unwrap();
                    sums.remove(tf - origin, &xf);
                }
                if step > 60 && step % 7 == 0 {
                    let samples: Vec<_> = window.iter().map(|(tj, xj)| (tj - t, *xj)).collect();
                    let got = sums.fit_at(t - origin).unwrap();
                    let want = direct(&samples, order, 0.0);
                    assert!(close(&got, &want, 1e-10), "order {order} step {step}");
                }
            }
        }
    }

    #[test]
    fn too_few_distinct_instants_are_singular() {
        let mut sums = PowerSums::new(2);
        sums.add(0.0, &[1.0; CHANNELS]);
        sums.add(0.5, &[2.0; CHANNELS]);
        assert!(sums.fit_at(0.5).is_none());
        sums.add(1.0, &[2.0; CHANNELS]);
        assert!(sums.fit_at(0.5).is_some());
    }

    #[test]
    fn a_nan_sample_shows_in_the_sums() {
        let mut sums = PowerSums::new(2);
        sums.add(0.0, &[1.0; CHANNELS]);
        assert!(sums.is_finite());
        let mut x = [1.0; CHANNELS];
        x[4] = f64::NAN;
        sums.add(0.1, &x);
        assert!(!sums.is_finite());
    }
}
