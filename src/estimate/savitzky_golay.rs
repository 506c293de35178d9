//! A local polynomial (Savitzky–Golay) fit on SE(3) over a window in seconds, streamed: each
//! sample updates sliding power sums ([`PowerSums`]) instead of refitting the window.
//!
//! Position components are fitted directly; orientation in the tangent space at an anchor
//! rotation R_a, ψ_j = log(R_j·R_aᵀ), mapped back exactly: R(t) = exp(ψ(t))·R_a,
//! ω = J_l(ψ)·ψ̇. The fit uses the real sample times, so irregular sampling and dropouts need
//! no resampling; which samples a window holds, when it is full and where it is evaluated are
//! the refit's ([`FitWindow`]).
//!
//! The anchor is the newest sample at the last rebuild; a rebuild (every [`REBUILD_WINDOWS`]
//! of a window, and when a non-finite sample has left the window) takes the newest sample as
//! the anchor and the time origin and sums the window afresh, so the rounding of the sliding
//! updates never accumulates beyond one rebuild period, however long the stream. The reference
//! refit ([`super::SavitzkyGolayRefit`]) fits in the tangent space at the sample nearest the
//! evaluation instant instead: the two charts differ by the second-order terms of the
//! Baker–Campbell–Hausdorff formula in the rotation across the chart's distance, so the
//! estimates agree to within a tolerance rather than bit for bit (`tests/estimate.rs` states
//! and tests it); they are equal for a rotation about a fixed axis.

use super::power_sums::{PowerSums, CHANNELS};
use super::{EstimatorError, FitMode, FitWindow, RelativePose, SensedTwist, TwistEstimator};
use crate::math::{so3_exp, so3_left_jacobian, so3_log, Mat3, Vec3};
use crate::screw::Twist;
use std::collections::VecDeque;

/// Windows between rebuilds: each costs one logarithm per sample of the window, so half a
/// window adds two per sample and keeps the anchor within half a window of the newest sample
/// (the refit's chart, for a causal fit). A quarter window halved the chart's difference from
/// the refit's (ω 1e-5 against 2e-5 rad/s); a whole window doubled it.
pub const REBUILD_WINDOWS: f64 = 0.5;

/// A streaming Savitzky–Golay twist estimator.
#[derive(Debug, Clone)]
pub struct SavitzkyGolay {
    window: FitWindow,
    buffer: VecDeque<Entry>,
    sums: PowerSums,
    anchor: Option<Anchor>,
    /// Poses in the buffer with a non-finite value.
    non_finite: usize,
    /// A non-finite value went into the sums: they are rebuilt once `non_finite` is 0.
    poisoned: bool,
}

/// The chart and time origin the sums are kept in.
#[derive(Debug, Clone, Copy)]
struct Anchor {
    t_s: f64,
    r_g_in_b: Mat3,
    r_g_in_b_t: Mat3,
}

/// One sample of the window with what it adds to the sums.
#[derive(Debug, Clone, Copy)]
struct Entry {
    pose: RelativePose,
    /// (t − t_anchor)/W.
    u: f64,
    /// p and ψ = log(R·R_aᵀ).
    x: [f64; CHANNELS],
}

impl Anchor {
    fn of(pose: &RelativePose) -> Self {
        Self {
            t_s: pose.t_s,
            r_g_in_b: pose.r_g_in_b,
            r_g_in_b_t: pose.r_g_in_b.transpose(),
        }
    }

    fn entry(&self, pose: &RelativePose, window_s: f64) -> Entry {
        let psi = so3_log(&(pose.r_g_in_b * self.r_g_in_b_t));
        let p = pose.p_g_in_b;
        Entry {
            pose: *pose,
            u: (pose.t_s - self.t_s) / window_s,
            x: [p.x, p.y, p.z, psi.x, psi.y, psi.z],
        }
    }
}

/// Whether a pose at `t_s` takes a new anchor and sums the window afresh, the last anchor taken at
/// `anchor_t_s` (`None`: none yet): every [`REBUILD_WINDOWS`] of the `window_s` window (and, in
/// [`SavitzkyGolay::push`], when the window is clean of a non-finite sample again).
pub(super) fn rebuild_due(anchor_t_s: Option<f64>, t_s: f64, window_s: f64) -> bool {
    anchor_t_s.is_none_or(|a| t_s - a >= REBUILD_WINDOWS * window_s)
}

impl Entry {
    /// A placeholder for `pose`, which the next rebuild computes.
    fn unsummed(pose: &RelativePose) -> Self {
        Self {
            pose: *pose,
            u: 0.0,
            x: [0.0; CHANNELS],
        }
    }
}

pub(super) fn is_finite(pose: &RelativePose) -> bool {
    pose.p_g_in_b.iter().all(|x| x.is_finite()) && pose.r_g_in_b.iter().all(|x| x.is_finite())
}

fn entry_is_finite(e: &Entry) -> bool {
    e.u.is_finite() && e.x.iter().all(|x| x.is_finite())
}

impl SavitzkyGolay {
    pub fn new(window_s: f64, order: usize, mode: FitMode) -> Result<Self, EstimatorError> {
        Ok(Self::empty(FitWindow::new(window_s, order, mode)?))
    }

    /// Before its first sample.
    fn empty(window: FitWindow) -> Self {
        Self {
            window,
            buffer: VecDeque::new(),
            sums: PowerSums::new(window.order),
            anchor: None,
            non_finite: 0,
            poisoned: false,
        }
    }

    /// Takes `pose` as the anchor and sums the window afresh.
    fn rebuild(&mut self, pose: &RelativePose) {
        let anchor = Anchor::of(pose);
        let w = self.window.window_s;
        self.sums.clear();
        self.poisoned = false;
        for e in self.buffer.iter_mut() {
            *e = anchor.entry(&e.pose, w);
            self.sums.add(e.u, &e.x);
            self.poisoned |= !entry_is_finite(e);
        }
        self.anchor = Some(anchor);
    }

    /// The estimator as the stream leaves it right after a rebuild at the newest of `held`, the
    /// poses its window then held (oldest first, in time order, finite), and that push's estimate:
    /// a rebuild sums the window afresh, so this is the streamed state bit for bit, whatever came
    /// before ([`super::TwistReplay`] starts its replays here).
    pub(super) fn rebuilt_on<'a>(
        window: FitWindow,
        held: impl IntoIterator<Item = &'a RelativePose>,
    ) -> (Self, Option<SensedTwist>) {
        let mut est = Self::empty(window);
        for pose in held {
            est.non_finite += usize::from(!is_finite(pose));
            est.buffer.push_back(Entry::unsummed(pose));
        }
        let Some(newest) = est.buffer.back().map(|e| e.pose) else {
            return (est, None);
        };
        est.rebuild(&newest);
        let twist = est.estimate(window.eval_time(newest.t_s), newest.t_s);
        (est, twist)
    }

    /// The fit at `t_e` once the window, whose newest sample is at `t_new`, is full.
    fn estimate(&self, t_e: f64, t_new: f64) -> Option<SensedTwist> {
        let span = t_new - self.buffer.front()?.pose.t_s;
        if !self.window.is_full(self.buffer.len(), span) {
            return None;
        }
        let anchor = self.anchor?;
        self.fit(&anchor, t_e, t_new)
    }

    fn fit(&self, anchor: &Anchor, t_e: f64, available_s: f64) -> Option<SensedTwist> {
        let w = self.window.window_s;
        let fit = self.sums.fit_at((t_e - anchor.t_s) / w)?;
        let (x, dx) = (fit.value, fit.derivative);
        let psi = Vec3::new(x[3], x[4], x[5]);
        let psi_dot = Vec3::new(dx[3], dx[4], dx[5]) / w;
        Some(SensedTwist {
            t_s: t_e,
            available_s,
            p_g_in_b: Vec3::new(x[0], x[1], x[2]),
            r_g_in_b: so3_exp(&psi) * anchor.r_g_in_b,
            twist: Twist {
                v: Vec3::new(dx[0], dx[1], dx[2]) / w,
                omega: so3_left_jacobian(&psi) * psi_dot,
            },
        })
    }
}

impl TwistEstimator for SavitzkyGolay {
    fn push(&mut self, pose: &RelativePose) -> Option<SensedTwist> {
        if let Some(last) = self.buffer.back() {
            // Negated on purpose: a NaN instant is rejected too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(pose.t_s > last.pose.t_s) {
                return None;
            }
        }
        let t_e = self.window.eval_time(pose.t_s);
        let oldest_kept = self.window.oldest_kept(t_e);
        while let Some(old) = self.buffer.front().filter(|e| e.pose.t_s < oldest_kept) {
            let old = *old;
            self.sums.remove(old.u, &old.x);
            self.non_finite -= usize::from(!is_finite(&old.pose));
            self.buffer.pop_front();
        }
        self.non_finite += usize::from(!is_finite(pose));
        let due = rebuild_due(self.anchor.map(|a| a.t_s), pose.t_s, self.window.window_s);
        let clean_again = self.poisoned && self.non_finite == 0;
        match self.anchor {
            Some(anchor) if !due && !clean_again => {
                let e = anchor.entry(pose, self.window.window_s);
                self.sums.add(e.u, &e.x);
                self.poisoned |= !entry_is_finite(&e);
                self.buffer.push_back(e);
            }
            _ => {
                self.buffer.push_back(Entry::unsummed(pose));
                self.rebuild(pose);
            }
        }
        self.estimate(t_e, pose.t_s)
    }

    fn delay_s(&self, _dt_s: f64) -> f64 {
        self.window.delay_s()
    }

    fn describe(&self) -> String {
        self.window.describe()
    }
}
