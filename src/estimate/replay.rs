//! The estimates a streamed twist estimator gives, worked out only over the span a caller asks
//! for, to the last bit.
//!
//! Algorithm 2 scores its fit's estimates only over a detection's window, so fitting every sample
//! of every segment for it (a third of a default pipeline's pass) is spent on spans nobody asks
//! about. [`TwistReplay`] keeps the poses instead and, when asked, replays the estimator over the
//! span from a point where a fresh estimator is in the streamed state bit for bit: for the
//! streamed fit, its last rebuild before the span (a rebuild sums the window afresh, so its state
//! is a function of the window's poses alone, [`SavitzkyGolay::rebuilt_on`]); for the difference,
//! the sample before. That holds while the poses come finite and each strictly later than the one
//! before, which is what the sensor guard passes on; the first pose that does not turns the replay
//! into the streamed estimator itself, caught up from the kept poses, which from then on keeps
//! every estimate as it comes.

use std::collections::VecDeque;

use super::difference::instant_between;
use super::savitzky_golay::{is_finite, rebuild_due};
use super::{
    BackwardDifference, EstimatorConfig, EstimatorError, FitWindow, RelativePose, SavitzkyGolay,
    SensedTwist, TwistEstimator,
};

/// A twist estimator's estimates of a pose stream, each with what its caller tagged it with at
/// the instant it describes, kept for [`TwistReplay::estimates_from`] over the last `retain_s`.
pub struct TwistReplay<T> {
    kind: Kind,
    retain_s: f64,
    mode: Mode<T>,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Fit(FitWindow),
    Difference,
}

enum Mode<T> {
    /// The poses, replayed when asked.
    Kept(Kept<T>),
    /// The estimator itself, and every estimate it gave (of the last `retain_s` at least).
    Streamed {
        estimator: Box<dyn TwistEstimator>,
        estimates: Vec<(SensedTwist, T)>,
    },
}

/// A tagged estimate, as a replay hands it over.
type Tagged<T> = (SensedTwist, T);

struct Kept<T> {
    /// Every pose pushed, oldest first, with its tag (`None` where the caller gave none).
    poses: VecDeque<(RelativePose, Option<T>)>,
    /// The absolute index of `poses[0]` (the count of poses forgotten).
    first: usize,
    /// The streamed fit's rebuilds, absolute indices, oldest first (none for the difference).
    rebuilds: VecDeque<usize>,
}

impl<T: Clone> TwistReplay<T> {
    /// The estimates of `config`'s estimator, answerable back to `retain_s` before the newest pose.
    pub fn new(config: &EstimatorConfig, retain_s: f64) -> Result<Self, EstimatorError> {
        let kind = match *config {
            EstimatorConfig::Difference => Kind::Difference,
            EstimatorConfig::SavitzkyGolay {
                window_s,
                order,
                mode,
            } => Kind::Fit(FitWindow::new(window_s, order, mode)?),
        };
        Ok(Self {
            kind,
            retain_s,
            mode: Mode::Kept(Kept {
                poses: VecDeque::new(),
                first: 0,
                rebuilds: VecDeque::new(),
            }),
        })
    }

    /// Takes the next pose. `tag` is asked for what the estimate this pose completes carries, at
    /// the instant that estimate describes (now, so it reads what its caller knows now).
    pub fn push(&mut self, pose: &RelativePose, tag: impl FnOnce(f64) -> Option<T>) {
        if let Mode::Kept(kept) = &self.mode {
            let regular = pose.t_s.is_finite()
                && is_finite(pose)
                && kept.poses.back().is_none_or(|(p, _)| pose.t_s > p.t_s);
            if !regular {
                self.stream();
            }
        }
        match &mut self.mode {
            Mode::Streamed {
                estimator,
                estimates,
            } => {
                let Some(est) = estimator.push(pose) else {
                    return;
                };
                if let Some(t) = tag(est.t_s) {
                    estimates.push((est, t));
                }
                forget_before(estimates, |(e, _)| e.t_s, self.retain_s);
            }
            Mode::Kept(kept) => {
                let newest = kept.poses.back().map(|(p, _)| p.t_s);
                let instant = match self.kind {
                    Kind::Fit(w) => Some(w.eval_time(pose.t_s)),
                    Kind::Difference => newest.map(|t| instant_between(t, pose.t_s)),
                };
                if let Kind::Fit(w) = self.kind {
                    let anchor_t_s = kept.rebuilds.back().map(|&i| kept.pose(i).t_s);
                    if rebuild_due(anchor_t_s, pose.t_s, w.window_s) {
                        kept.rebuilds.push_back(kept.first + kept.poses.len());
                    }
                }
                kept.poses.push_back((*pose, instant.and_then(tag)));
                kept.forget(self.kind, self.retain_s);
            }
        }
    }

    /// The estimates describing `from_s` or later, in order, each with its tag: those the
    /// streamed estimator gives from that instant on and the caller tagged. `from_s` must lie
    /// within `retain_s` of the newest pose.
    pub fn estimates_from(&self, from_s: f64) -> Vec<Tagged<T>> {
        match &self.mode {
            Mode::Kept(kept) => kept.replay(self.kind, from_s).1,
            Mode::Streamed { estimates, .. } => {
                let i = estimates.partition_point(|(e, _)| e.t_s < from_s);
                estimates[i..].to_vec()
            }
        }
    }

    /// Whether the poses stopped coming finite and in time order, so that the estimator runs on
    /// every pose.
    pub fn is_streamed(&self) -> bool {
        matches!(self.mode, Mode::Streamed { .. })
    }

    /// The estimator caught up with the kept poses, and their estimates.
    fn stream(&mut self) {
        let Mode::Kept(kept) = &self.mode else {
            return;
        };
        let (estimator, estimates) = kept.replay(self.kind, f64::NEG_INFINITY);
        self.mode = Mode::Streamed {
            estimator,
            estimates,
        };
    }
}

impl<T: Clone> Kept<T> {
    fn pose(&self, i: usize) -> &RelativePose {
        &self.poses[i - self.first].0
    }

    /// The first kept pose (relative index) whose estimate describes `from_s` or later.
    fn first_from(&self, kind: Kind, from_s: f64) -> usize {
        self.poses.partition_point(|(p, _)| match kind {
            Kind::Fit(w) => w.eval_time(p.t_s) < from_s,
            Kind::Difference => p.t_s < from_s,
        })
    }

    /// The streamed fit's last rebuild at or before the relative index `i` (the oldest kept if
    /// none is that old), absolute.
    fn rebuild_before(&self, i: usize) -> Option<usize> {
        let n = self.rebuilds.partition_point(|&r| r <= self.first + i);
        self.rebuilds.get(n.saturating_sub(1)).copied()
    }

    /// The relative index of the oldest pose the window held at the rebuild at absolute `r`.
    fn held_from(&self, w: FitWindow, r: usize) -> usize {
        let oldest = w.oldest_kept(w.eval_time(self.pose(r).t_s));
        self.poses.partition_point(|(p, _)| p.t_s < oldest)
    }

    /// The estimator replayed from where it is the streamed one again before `from_s` to the
    /// newest pose, and the tagged estimates from `from_s` on.
    fn replay(&self, kind: Kind, from_s: f64) -> (Box<dyn TwistEstimator>, Vec<Tagged<T>>) {
        let i0 = self.first_from(kind, from_s);
        let mut out = Vec::new();
        let mut keep = |est: Option<SensedTwist>, tag: &Option<T>| {
            if let (Some(e), Some(t)) = (est, tag) {
                if e.t_s >= from_s {
                    out.push((e, t.clone()));
                }
            }
        };
        let (mut estimator, start): (Box<dyn TwistEstimator>, usize) = match kind {
            Kind::Fit(w) => match self.rebuild_before(i0) {
                None => (
                    Box::new(SavitzkyGolay::rebuilt_on(w, []).0),
                    self.poses.len(),
                ),
                Some(r) => {
                    let ri = r - self.first;
                    let held = self.poses.range(self.held_from(w, r)..=ri).map(|(p, _)| p);
                    let (est, twist) = SavitzkyGolay::rebuilt_on(w, held);
                    keep(twist, &self.poses[ri].1);
                    (Box::new(est), ri + 1)
                }
            },
            Kind::Difference => (
                Box::new(BackwardDifference::default()),
                i0.saturating_sub(1),
            ),
        };
        for (pose, tag) in self.poses.range(start..) {
            keep(estimator.push(pose), tag);
        }
        (estimator, out)
    }

    /// Drops what no replay within `retain_s` of the newest pose needs, once the kept poses
    /// reach back twice that (so each is moved O(1) times).
    fn forget(&mut self, kind: Kind, retain_s: f64) {
        let (Some((oldest, _)), Some((newest, _))) = (self.poses.front(), self.poses.back()) else {
            return;
        };
        if oldest.t_s >= newest.t_s - 2.0 * retain_s {
            return;
        }
        let i_keep = self.first_from(kind, newest.t_s - retain_s);
        let drop = match kind {
            Kind::Fit(w) => {
                let Some(r) = self.rebuild_before(i_keep) else {
                    return;
                };
                while self.rebuilds.front().is_some_and(|&x| x < r) {
                    self.rebuilds.pop_front();
                }
                self.held_from(w, r)
            }
            Kind::Difference => i_keep.saturating_sub(1),
        };
        self.poses.drain(..drop);
        self.first += drop;
    }
}

/// Drops the entries of `track` (in time order, `t_s` their instants) older than `retain_s`
/// before its newest, once they reach twice that (so each entry is moved O(1) times).
pub fn forget_before<T>(track: &mut Vec<T>, t_s: impl Fn(&T) -> f64, retain_s: f64) {
    let (Some(first), Some(last)) = (track.first(), track.last()) else {
        return;
    };
    let last_s = t_s(last);
    if t_s(first) < last_s - 2.0 * retain_s {
        let n = track.partition_point(|e| t_s(e) < last_s - retain_s);
        track.drain(..n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::FitMode;
    use crate::math::{so3_exp, Vec3};

    /// A bending end disk at irregular instants (80 Hz with jitter and every 37th sample
    /// dropped), with a deterministic wobble standing for the trackers' noise.
    fn poses(n: usize) -> Vec<RelativePose> {
        (0..n)
            .filter(|i| i % 37 != 5)
            .map(|i| {
                let t = i as f64 / 80.0 + 0.002 * (i as f64 * 1.7).sin();
                let wobble = 1e-4 * (i as f64 * 2.3).sin();
                RelativePose {
                    t_s: t,
                    p_g_in_b: Vec3::new(0.01 * (0.3 * t).sin() + wobble, 0.002 * t, 0.06),
                    r_g_in_b: so3_exp(&Vec3::new(0.4 * (0.3 * t).sin(), 0.1 * t, wobble)),
                }
            })
            .collect()
    }

    fn configs() -> Vec<EstimatorConfig> {
        let mut c = vec![EstimatorConfig::Difference];
        for (window_s, order) in [(0.4, 2), (0.6, 2), (0.25, 1), (0.5, 3)] {
            for mode in [FitMode::Causal, FitMode::Centred] {
                c.push(EstimatorConfig::SavitzkyGolay {
                    window_s,
                    order,
                    mode,
                });
            }
        }
        c
    }

    fn bits(e: &[(SensedTwist, f64)]) -> Vec<String> {
        e.iter().map(|x| format!("{x:?}")).collect()
    }

    /// The streamed estimator pushed every pose: its tagged estimates.
    fn streamed(config: &EstimatorConfig, poses: &[RelativePose]) -> Vec<(SensedTwist, f64)> {
        let mut est = config.build().unwrap();
        poses
            .iter()
            .filter_map(|p| est.push(p))
            .map(|e| (e, 3.0 * e.t_s))
            .collect()
    }

    #[test]
    fn a_replay_gives_the_streamed_estimates_bit_for_bit() {
        let poses = poses(1600); // 20 s, against a retention of 2 s: forgotten ten times over
        let retain_s = 2.0;
        for config in configs() {
            let all = streamed(&config, &poses);
            let mut replay = TwistReplay::new(&config, retain_s).unwrap();
            for (i, p) in poses.iter().enumerate() {
                replay.push(p, |t| Some(3.0 * t));
                if i % 97 != 0 && i + 1 != poses.len() {
                    continue;
                }
                for back_s in [0.0, 0.013, 0.3, 0.77, 1.5, retain_s] {
                    let from_s = p.t_s - back_s;
                    let want: Vec<_> = all
                        .iter()
                        .filter(|(e, _)| e.t_s >= from_s && e.available_s <= p.t_s)
                        .copied()
                        .collect();
                    assert_eq!(
                        bits(&replay.estimates_from(from_s)),
                        bits(&want),
                        "{config:?} at {} s from {from_s} s",
                        p.t_s
                    );
                }
            }
            assert!(!replay.is_streamed());
            // What it keeps stays bounded: about twice the retention, and the window.
            let Mode::Kept(kept) = &replay.mode else {
                unreachable!()
            };
            assert!(kept.poses.len() < 2 * 80 * 3, "{}", kept.poses.len());
            assert!(kept.first > 0);
        }
    }

    #[test]
    fn an_untagged_estimate_is_left_out() {
        let poses = poses(200);
        let config = EstimatorConfig::default();
        let mut replay = TwistReplay::new(&config, 10.0).unwrap();
        for p in &poses {
            replay.push(p, |t| (t > 1.5).then_some(3.0 * t));
        }
        let want: Vec<_> = streamed(&config, &poses)
            .into_iter()
            .filter(|(e, _)| e.t_s > 1.5)
            .collect();
        assert_eq!(bits(&replay.estimates_from(0.0)), bits(&want));
        assert!(!want.is_empty());
    }

    #[test]
    fn a_stream_out_of_order_or_not_finite_is_estimated_as_it_comes() {
        let clean = poses(600);
        let mut nan = clean[300];
        nan.p_g_in_b.x = f64::NAN;
        let mut nan_t = clean[420];
        nan_t.t_s = f64::NAN;
        let mut irregular = clean.clone();
        irregular.insert(200, clean[199]); // the same instant again
        irregular.insert(250, clean[240]); // backwards
        irregular.insert(320, nan);
        irregular.insert(450, nan_t);
        for config in configs() {
            let all = streamed(&config, &irregular);
            let mut replay = TwistReplay::new(&config, 30.0).unwrap();
            for (i, p) in irregular.iter().enumerate() {
                replay.push(p, |t| Some(3.0 * t));
                assert_eq!(replay.is_streamed(), i >= 200, "{config:?} at pose {i}");
            }
            // Everything from the start on, the replayed part and the streamed part alike.
            let want: Vec<_> = all.iter().filter(|(e, _)| e.t_s >= 0.0).copied().collect();
            assert_eq!(bits(&replay.estimates_from(0.0)), bits(&want), "{config:?}");
        }
    }
}
