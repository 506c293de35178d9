//! How `beam` weighs its hypotheses: a segment's disks, no contact and a distal contact's load
//! on its own evidence (`Odds`), the arm's posterior over one window, and the two joined into
//! one answer (docs/methods.md, "`beam`").

use super::{ArmProximal, Config, DistalClaim, Evidence, NoContact};
use crate::kinematics::{soft_stationarity_cost, stationarity_cost};
use crate::localize::Localization;
use crate::math::{Mat3, Vec3};

/// Segment k's disks weighed on its own evidence so far.
pub(super) struct Weighed {
    pub odds: Odds,
    /// P(disk j | a contact on the segment), tempered, index j − 1.
    pub given_contact: Vec<f64>,
    /// The most probable disk, index j − 1.
    pub best: usize,
    /// The segment's own odds of no contact of its own: none at all, or a distal contact's load.
    pub no_contact: f64,
}

impl Weighed {
    /// The answer for segment `k`, joined to the arm's posterior `segment_posterior` where
    /// there is one (index 0 none, m segment m): a contact on this segment as the whole arm
    /// weighs it, so that every segment's answer and the arm's are one posterior, P(segment k,
    /// disk j) = P(k) · P(j | k); without it, on the segment's own odds against none or a
    /// distal contact's load.
    pub fn joined(&self, k: usize, segment_posterior: Vec<f64>, sigma_m: f64) -> Localization {
        let here = segment_posterior
            .get(k)
            .map_or(1.0 - self.no_contact, |p| *p);
        let posterior: Vec<f64> = self.given_contact.iter().map(|p| p * here).collect();
        Localization {
            probability: Some(posterior[self.best]),
            posterior,
            no_contact: Some(1.0 - here),
            segment_posterior,
            ..Localization::at_disk(self.best + 1, sigma_m)
        }
    }
}

/// A detection's hypotheses weighed on the evidence so far, in logs.
pub(super) struct Odds {
    /// Per disk, given a contact (unnormalized).
    pub given_contact: Vec<f64>,
    /// Per disk, the Bayes factor of a contact there against none.
    pub contact: Vec<f64>,
    /// Per disk, against no contact of the segment's own, its base wherever its sensor says.
    pub contact_on_base: Vec<f64>,
    /// The Bayes factor of a force on the end disk that does not hold it (a distal contact's
    /// load) against none.
    pub load_at_end: f64,
}

impl Odds {
    /// The log Bayes factor against none of a contact beyond disk 1 (each disk a prior 1/N). A
    /// contact at disk 1, by the base, holds the proximal segment's end disk as a contact there
    /// does: the trackers cannot tell the two apart, so the proximal segment keeps it.
    pub(super) fn beyond_disk_1(&self) -> f64 {
        log_sum_exp(self.contact[1..].iter().copied()) - (self.contact.len() as f64).ln()
    }
}

impl Evidence {
    /// This detection's contact as a proximal segment weighs it, on `odds` (its own).
    pub(super) fn distal_claim(&self, odds: &Odds) -> DistalClaim {
        DistalClaim {
            detected_s: self.started_s,
            t_s: self.now_s,
            log_bf: odds.beyond_disk_1(),
        }
    }

    /// How far disk i's fitted positions are from staying against the obstacle, sinking into
    /// it by `compliance_mm_n` of its force if that explains them.
    fn stays(&self, i: usize, config: &Config) -> f64 {
        soft_stationarity_cost(
            &self.positions[i],
            &self.pushes[i],
            &self.normals[i],
            config.slack_m,
            config.compliance_m_per_n,
        )
    }

    /// The hypotheses' odds on the evidence so far (none before two samples).
    pub(super) fn odds(&self, config: &Config) -> Option<Odds> {
        if self.samples < 2 {
            return None;
        }
        // Samples closer than the correlation time say the same thing: weigh each by dt/τ.
        let span_s = (self.last_t_s - self.started_s).max(f64::EPSILON);
        let per_sample = (span_s / self.samples as f64 / config.correlation_s).min(1.0);
        let per_reading = match self.readings {
            0 => 0.0,
            n => (span_s / n as f64 / config.correlation_s).min(1.0),
        };
        let load_cells = |i: usize| self.load_cell_log_bf[i] * per_reading;
        let disks = self.fit_cost.len();
        // Which disk, given a contact: its stationarity (and the fits' cost, by `fit_weight`),
        // and what the load cells say.
        let given_contact = (0..disks)
            .map(|i| {
                let cost = config.fit_weight * self.fit_cost[i] + self.stays(i, config);
                -cost * per_sample + load_cells(i)
            })
            .collect();
        // Contact or none, even odds before the evidence, a disk's contact uniform over the
        // disks: against no contact, where the disk would move as commanded (its contact-free
        // fit's offset from the command stays on one plane), a contact holds it on one plane
        // itself; and the fits' evidence of a force at the disk against none, and the load
        // cells'.
        let against = |free_offsets: &[Vec<(Vec3, Mat3)>]| -> Vec<f64> {
            (0..disks)
                .map(|i| {
                    let moves =
                        stationarity_cost(&free_offsets[i], &self.normals[i], config.slack_m);
                    let stays = self.stays(i, config);
                    let motion = match config.no_contact {
                        NoContact::Fit => 0.0,
                        _ => moves - stays,
                    };
                    let fit = match config.no_contact {
                        NoContact::Motion => 0.0,
                        _ => self.log_evidence[i] - self.free_log_evidence,
                    };
                    (motion + fit) * per_sample + load_cells(i)
                })
                .collect()
        };
        let contact = against(&self.free_offsets);
        // The same against the commanded arc on the sensed base: a distal segment whose base a
        // contact holds follows it so.
        let contact_on_base = against(&self.free_offsets_on_base);
        // A distal contact's load on the end disk, which it does not hold still: the fits'
        // evidence of a force there against none.
        let load_at_end = (self.log_evidence[disks - 1] - self.free_log_evidence) * per_sample
            + load_cells(disks - 1);
        Some(Odds {
            given_contact,
            contact,
            contact_on_base,
            load_at_end,
        })
    }
}

/// The arm's posterior from each segment's odds over one window (`None`: a segment without
/// evidence, which weighs 1): no contact (index 0) and a contact on segment m (index m)
/// (docs/methods.md, "The arm's posterior"). One contact on the arm or none, even odds before
/// the evidence, a contact uniform over the segments and then over their disks, each segment's
/// hypotheses against its free arc on its sensed base. A contact on segment m weighs m's own
/// Bayes factor at each disk and, on every more proximal segment, its load on the end disk
/// (`proximal_mode`); the more distal segments ride on their held bases (1). None weighs each
/// segment's free arc on the commanded robot, which its end disk tells from its sensed base.
pub(super) fn arm_posterior(odds: &[Option<Odds>], proximal_mode: ArmProximal) -> Vec<f64> {
    let ln_segments = (odds.len() as f64).ln();
    let mut proximal = 0.0;
    let mut log_weights = vec![0.0];
    for o in odds {
        let Some(o) = o else {
            log_weights.push(proximal - ln_segments);
            continue;
        };
        let n = o.contact_on_base.len();
        log_weights.push(log_mean_exp(o.contact_on_base.iter().copied()) + proximal - ln_segments);
        // None: the segment as commanded on the commanded robot, not on its sensed base,
        // which its end disk tells apart (the two are one for segment 1).
        log_weights[0] -= o.contact[n - 1] - o.contact_on_base[n - 1];
        let held = o.contact_on_base[n - 1];
        proximal += match proximal_mode {
            ArmProximal::Held => held,
            ArmProximal::HeldOrNone => log_mean_exp([0.0, held].into_iter()),
            ArmProximal::Load => o.load_at_end,
            ArmProximal::LoadOrNone => log_mean_exp([0.0, o.load_at_end].into_iter()),
        };
    }
    normalized(&log_weights)
}

/// exp(l_i) over their sum, computed from the largest l.
pub(super) fn normalized(log_weights: &[f64]) -> Vec<f64> {
    let top = log_weights
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log_weights.iter().map(|l| (l - top).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

/// ln((1/n) Σ exp(l_i)).
pub(super) fn log_mean_exp(log_weights: impl Iterator<Item = f64>) -> f64 {
    let l: Vec<f64> = log_weights.collect();
    log_sum_exp(l.iter().copied()) - (l.len() as f64).ln()
}

/// ln Σ exp(l_i), computed from the largest l.
pub(super) fn log_sum_exp(log_weights: impl Iterator<Item = f64>) -> f64 {
    let l: Vec<f64> = log_weights.collect();
    let top = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    top + l.iter().map(|x| (x - top).exp()).sum::<f64>().ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_sums_are_the_sums_of_their_exponentials_even_past_overflow() {
        let l = [-1.5, 0.25, 2.0];
        let sum: f64 = l.iter().map(|x: &f64| x.exp()).sum();
        assert!((log_sum_exp(l.iter().copied()) - sum.ln()).abs() < 1e-12);
        assert!((log_mean_exp(l.iter().copied()) - (sum / 3.0).ln()).abs() < 1e-12);
        // Shifted by 1000, where exp overflows: the same less the shift.
        let shifted = l.map(|x| x + 1000.0);
        assert!((log_sum_exp(shifted.iter().copied()) - 1000.0 - sum.ln()).abs() < 1e-9);
        let p = normalized(&shifted);
        assert!(
            (p.iter().sum::<f64>() - 1.0).abs() < 1e-12 && (p[2] - 2f64.exp() / sum).abs() < 1e-12
        );
        // Beyond disk 1: disks 2..N at a prior of 1/N each; a single disk has nothing beyond.
        let odds = |contact: &[f64]| Odds {
            given_contact: Vec::new(),
            contact: contact.to_vec(),
            contact_on_base: Vec::new(),
            load_at_end: 0.0,
        };
        let beyond = odds(&l).beyond_disk_1();
        assert!((beyond - ((0.25f64.exp() + 2f64.exp()) / 3.0).ln()).abs() < 1e-12);
        assert_eq!(odds(&[3.0]).beyond_disk_1(), f64::NEG_INFINITY);
    }

    #[test]
    fn the_arms_posterior_is_even_odds_without_evidence_and_follows_one_contacts_loads() {
        // Against the commanded robot as against the sensed base but for `base_off` at the
        // end disk: none is the commanded robot, which the sensed base left by that much.
        let odds_off = |own: &[f64], load_at_end: f64, base_off: f64| {
            let mut contact = own.to_vec();
            *contact.last_mut().unwrap() += base_off;
            Some(Odds {
                given_contact: Vec::new(),
                contact,
                contact_on_base: own.to_vec(),
                load_at_end,
            })
        };
        let odds = |own: &[f64], load_at_end: f64| odds_off(own, load_at_end, 0.0);
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        // No evidence: none 1/2, a contact's half spread evenly over the segments, whatever a
        // segment without evidence (None) or a proximal mode does.
        let flat = [odds(&[0.0, 0.0], 0.0), None, odds(&[0.0; 3], 0.0)];
        for mode in [ArmProximal::Held, ArmProximal::LoadOrNone] {
            let p = arm_posterior(&flat, mode);
            assert!(close(&p, &[0.5, 1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0]), "{p:?}");
        }
        // Segment 2 at its disk 1 by e^4 against its free arc, segment 1 loaded at its end by
        // e^3, segment 3 nothing: the weights in closed form.
        let arm = [
            odds(&[-1.0, 0.5], 3.0),
            odds(&[4.0, 0.0], -2.0),
            odds(&[0.0], 0.0),
        ];
        let own = |l: &[f64]| l.iter().map(|x: &f64| x.exp()).sum::<f64>() / l.len() as f64;
        let w1 = own(&[-1.0, 0.5]) / 3.0;
        let w2 = own(&[4.0, 0.0]) * 3f64.exp() / 3.0;
        let w3 = 3f64.exp() * (-2f64).exp() / 3.0;
        let total = 1.0 + w1 + w2 + w3;
        let p = arm_posterior(&arm, ArmProximal::Load);
        assert!(
            close(&p, &[1.0 / total, w1 / total, w2 / total, w3 / total]),
            "{p:?}"
        );
        // Or none: a proximal load too small to see costs at most ln 2 (here segment 1 under a
        // contact on segment 2 weighs (1 + e^{-50})/2).
        let unseen = [odds(&[-50.0], -50.0), odds(&[6.0], 0.0)];
        let p = arm_posterior(&unseen, ArmProximal::LoadOrNone);
        let w2 = 6f64.exp() * (1.0 + (-50f64).exp()) / 2.0 / 2.0;
        let w1 = (-50f64).exp() / 2.0;
        let total = 1.0 + w1 + w2;
        assert!(close(&p, &[1.0 / total, w1 / total, w2 / total]), "{p:?}");
        assert!(arm_posterior(&unseen, ArmProximal::Load)[2] < 1e-15);
        // A sensed base that left the commanded robot by e^5 at segment 2's end disk weighs
        // none down by that much, and no contact hypothesis.
        let off = [odds(&[-50.0], -50.0), odds_off(&[6.0], 0.0, 5.0)];
        let p = arm_posterior(&off, ArmProximal::LoadOrNone);
        let total = (-5f64).exp() + w1 + w2;
        assert!(
            close(&p, &[(-5f64).exp() / total, w1 / total, w2 / total]),
            "{p:?}"
        );
    }
}
