//! `attribution = change`: the touched segment from how the residual changed across the alarm.
//!
//! At the instant eq 12's derivative crosses its level the contact force is small, and the
//! residual Q_C is mostly the free-motion model's own error (which moves slowly) and the
//! impact's transient, which reaches every segment's lines. Two things remove them: the fit
//! reads Q_C's change since `baseline_s` before the alarm (the model's error drops out), and
//! it reads it `delay_s` after the alarm (the transient has passed; the detection comes that
//! much later). Each entry of the change is weighed by its free-motion noise over that span
//! (`CALIBRATION`'s `residual_change`), so a hypothesis' unexplained part is a χ²; the most
//! proximal segment whose best disk leaves at most `margin` more than the best of all is
//! blamed, a likelihood-ratio test: a distal hypothesis has more freedom and always explains a
//! little more, and `margin` = 9 (3σ of one degree of freedom) is what that freedom may buy by
//! chance. No contact is a hypothesis too: unless the best contact explains `evidence` more of
//! the weighed change than no contact does (16: χ² of three degrees of freedom at 0.1 %), or eq
//! 11's force is over the level as well (a load that built up too slowly to change much), the
//! alarm is dropped. And every segment is a hypothesis, the detected ones too: a change that a
//! contact already found explains is no new contact.

use std::collections::VecDeque;

use nalgebra::DVector;

/// The test's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ChangeSettings {
    /// The change is taken from this long before the alarm, s.
    pub baseline_s: f64,
    /// The segment is chosen this long after the alarm, s.
    pub delay_s: f64,
    /// χ² units.
    pub margin: f64,
    /// What the best contact must explain beyond no contact, χ² units.
    pub evidence: f64,
    /// The share of the identified stiffness's correction taken as its error: the correction's
    /// change across the alarm adds that share of itself to each entry's noise (0: none).
    pub stiffness_doubt: f64,
}

/// The mean residuals of the last `span_s`, and the one before: what a change over `span_s` is
/// taken from (the attribution's, and its noise calibration's in
/// `examples/calibrate_kastner.rs`).
pub struct ResidualHistory {
    span_s: f64,
    /// (instant, mean Q_C), oldest first.
    past: VecDeque<(f64, DVector<f64>)>,
}

impl ResidualHistory {
    pub fn new(span_s: f64) -> Self {
        Self {
            span_s,
            past: VecDeque::new(),
        }
    }

    /// Keeps the residual at `t_s` and drops what the span no longer needs.
    pub fn push(&mut self, t_s: f64, q_c: &DVector<f64>) {
        self.past.push_back((t_s, q_c.clone()));
        while self
            .past
            .get(1)
            .is_some_and(|(t1, _)| t_s - t1 >= self.span_s - 1e-9)
        {
            self.past.pop_front();
        }
    }

    /// The last residual at or before `t_s` (within a hair of float time).
    pub fn at_or_before(&self, t_s: f64) -> Option<&DVector<f64>> {
        self.past
            .iter()
            .take_while(|(t, _)| *t <= t_s + 1e-9)
            .last()
            .map(|(_, q)| q)
    }

    /// The oldest residual kept.
    pub fn oldest(&self) -> Option<&DVector<f64>> {
        self.past.front().map(|(_, q)| q)
    }

    /// The newest residual kept.
    pub fn newest(&self) -> Option<&DVector<f64>> {
        self.past.back().map(|(_, q)| q)
    }

    /// `now` less the last residual at or before `t_s` (the oldest kept if none is that old).
    pub fn change_since(&self, t_s: f64, now: &DVector<f64>) -> Option<DVector<f64>> {
        let then = self.at_or_before(t_s).or(self.oldest())?;
        Some(now - then)
    }

    pub fn clear(&mut self) {
        self.past.clear();
    }
}

/// The residual's recent past, and the test's settings.
pub(super) struct ChangeAttribution {
    pub settings: ChangeSettings,
    /// 1/σ of each entry's free-motion change over `baseline_s + delay_s` (the calibration's
    /// span).
    pub weights: DVector<f64>,
    /// Back to `baseline_s + delay_s`.
    history: ResidualHistory,
    /// What the identified stiffness added to each of them (empty where nothing is identified).
    corrections: ResidualHistory,
}

impl ChangeAttribution {
    pub fn new(settings: ChangeSettings, sigma: &[f64]) -> Self {
        Self {
            settings,
            weights: DVector::from_iterator(sigma.len(), sigma.iter().map(|s| 1.0 / s)),
            history: ResidualHistory::new(settings.baseline_s + settings.delay_s),
            corrections: ResidualHistory::new(settings.baseline_s + settings.delay_s),
        }
    }

    /// Keeps the sample's mean residual, and what the identified stiffness added to it.
    pub fn push(&mut self, t_s: f64, q_c: &DVector<f64>, correction: Option<&DVector<f64>>) {
        self.history.push(t_s, q_c);
        if let Some(c) = correction {
            self.corrections.push(t_s, c);
        }
    }

    /// 1/σ of each entry's change across the alarm at `armed_at_s`, now: the free-motion noise,
    /// and `stiffness_doubt` of the identified stiffness's change of the entry since the baseline
    /// (the correction is known only as well as the factor: the load cells' bias leaves a few
    /// per cent in it, which a fast motion's change carries into the test).
    pub fn weights_at(&self, armed_at_s: f64) -> std::borrow::Cow<'_, DVector<f64>> {
        let doubt = self.settings.stiffness_doubt;
        let since = armed_at_s - self.settings.baseline_s;
        let newest = self.corrections.newest().filter(|_| doubt > 0.0);
        match newest.and_then(|now| self.corrections.change_since(since, now)) {
            None => std::borrow::Cow::Borrowed(&self.weights),
            // Where the correction did not move, w / √1 is w to the bit.
            Some(dc) => std::borrow::Cow::Owned(DVector::from_fn(self.weights.len(), |i, _| {
                let w = self.weights[i];
                let extra = w * doubt * dc[i];
                w / (1.0 + extra * extra).sqrt()
            })),
        }
    }

    /// `q_now` less the last residual at or before `baseline_s` ahead of the alarm at
    /// `armed_at_s` (the oldest kept if none is that old).
    pub fn change(&self, armed_at_s: f64, q_now: &DVector<f64>) -> Option<DVector<f64>> {
        self.history
            .change_since(armed_at_s - self.settings.baseline_s, q_now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_change_is_taken_from_before_the_alarm() {
        let settings = ChangeSettings {
            baseline_s: 0.1,
            delay_s: 0.05,
            margin: 9.0,
            evidence: 16.0,
            stiffness_doubt: 0.0,
        };
        let mut a = ChangeAttribution::new(settings, &[1.0, 2.0]);
        for i in 0..40 {
            let t = i as f64 * 0.0125;
            a.push(t, &DVector::from_vec(vec![t, 2.0 * t]), None);
        }
        // Now 0.4875; alarm at 0.4375; baseline 0.1 before it: 0.3375 (exactly a sample).
        let q_now = DVector::from_vec(vec![0.4875, 0.975]);
        let d = a.change(0.4375, &q_now).unwrap();
        assert!((d[0] - 0.15).abs() < 1e-12, "{d}");
        assert!((d[1] - 0.30).abs() < 1e-12, "{d}");
        assert_eq!(a.weights.as_slice(), &[1.0, 0.5]);
        // Only what the span needs is kept: 0.3375 s (0.15 s back, exactly a sample) to now.
        assert_eq!(a.history.past.len(), 13);
    }

    #[test]
    fn the_identified_stiffness_s_change_adds_its_doubt_to_the_noise() {
        let settings = |doubt| ChangeSettings {
            baseline_s: 0.1,
            delay_s: 0.05,
            margin: 9.0,
            evidence: 16.0,
            stiffness_doubt: doubt,
        };
        let sigma = [2e-4, 1e-4, 3e-4, 1e-4];
        // The correction of entry 0 grows 1e-3 N·m a second; entry 2's stands still.
        let feed = |a: &mut ChangeAttribution, with: bool| {
            for i in 0..40 {
                let t = i as f64 * 0.0125;
                let c = DVector::from_vec(vec![1e-3 * t, 0.0, 5e-4, 0.0]);
                a.push(t, &DVector::zeros(4), with.then_some(&c));
            }
        };
        let mut a = ChangeAttribution::new(settings(0.1), &sigma);
        feed(&mut a, true);
        let w = a.weights_at(0.4375);
        // Since 0.3375 s the correction of entry 0 moved 0.15 s × 1e-3: σ² + (0.1 × that)².
        let want = 1.0 / (sigma[0].powi(2) + (0.1 * 1.5e-4f64).powi(2)).sqrt();
        assert!((w[0] / want - 1.0).abs() < 1e-12, "{} {want}", w[0]);
        // Where it did not move, the noise's own weight, to the bit.
        for i in 1..4 {
            assert_eq!(w[i], 1.0 / sigma[i], "entry {i}");
        }
        // No doubt, or nothing identified: the free-motion weights themselves.
        let mut b = ChangeAttribution::new(settings(0.0), &sigma);
        feed(&mut b, true);
        assert_eq!(b.weights_at(0.4375).as_slice(), b.weights.as_slice());
        let mut c = ChangeAttribution::new(settings(0.1), &sigma);
        feed(&mut c, false);
        assert_eq!(c.weights_at(0.4375).as_slice(), c.weights.as_slice());
    }
}
