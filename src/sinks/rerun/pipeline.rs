//! What the pipeline found, in a recording: μ_k and ε_k, the axodes, the events and the
//! localized disk's highlight.

use super::{axode, frames, layout, shapes, Localized, RerunError, RerunSink};
use crate::pipeline::{PipelineEvent, SmdRecord};

impl RerunSink {
    pub(super) fn log_records(&mut self, records: &[(usize, SmdRecord)]) -> Result<(), RerunError> {
        let Some(robot) = &self.robot else {
            return Ok(());
        };
        for (k, r) in records {
            let i = k - 1;
            let step = &r.step;
            let mu = step.score.unwrap_or(f64::NAN);
            // Near rest the sensed axis is noise and μ runs to decimetres: with the gate
            // closed it goes to its own series, so the plot's scale shows μ_k against ε_k.
            self.mu[i].push(step.t_s, if step.gate_open { mu } else { f64::NAN });
            if !step.gate_open && step.score.is_some() {
                self.gated[i].push(step.t_s, mu);
            }
            self.epsilon[i].push(step.t_s, step.threshold);
            for s in [&mut self.mu[i], &mut self.gated[i], &mut self.epsilon[i]] {
                s.flush_if_full(&self.rec)?;
            }
            let Some(base) = self
                .frames
                .at(step.t_s)
                .and_then(|b| b.get(i).copied().flatten())
            else {
                continue;
            };
            let sizes = axode::Sizes::of(robot, *k);
            // Without commanded motion there is no expected axis, and the sensed one is tracker
            // noise pointing anywhere: such samples are not drawn (their μ is still plotted).
            let Some(expected) = &step.isa_expected else {
                continue;
            };
            let (t, open) = (step.t_s, step.gate_open);
            self.expected[i].push(&self.rec, t, &base, expected, sizes, open)?;
            if let Some(isa) = &step.isa_sensed {
                self.sensed[i].push(&self.rec, t, &base, isa, sizes, open)?;
            }
        }
        Ok(())
    }

    pub(super) fn log_event(&mut self, event: &PipelineEvent) {
        match event {
            PipelineEvent::WindowStarted { segment, t_s } => self.log_text(
                layout::WINDOW_EVENTS,
                *t_s,
                "DEBUG",
                format!("segment {segment}: μ over ε, detection window started"),
            ),
            PipelineEvent::WindowReset { segment, t_s } => self.log_text(
                layout::WINDOW_EVENTS,
                *t_s,
                "DEBUG",
                format!("segment {segment}: detection window reset"),
            ),
            PipelineEvent::Detected { segment, detection } => {
                self.last_detection_s = detection.detected_available_s;
                // Noise starts and resets windows all the time; the main log shows the one
                // window that led to the detection, at its start.
                self.log_text(
                    layout::EVENTS,
                    detection.window_start_available_s,
                    "INFO",
                    format!(
                        "segment {segment}: detection window started (μ_{segment} > ε_{segment} \
                         with the gate open from here to the detection)"
                    ),
                );
                self.log_text(
                    layout::EVENTS,
                    detection.detected_available_s,
                    "WARN",
                    format!(
                        "segment {segment}: contact DETECTED at {:.3} s (window from {:.3} s)",
                        detection.detected_available_s, detection.window_start_available_s
                    ),
                );
            }
            PipelineEvent::SensorFault { fault } => self.log_text(
                layout::EVENTS,
                fault.detected_s,
                "ERROR",
                format!("SENSOR FAULT (not a contact): {}", describe_fault(fault)),
            ),
            PipelineEvent::SensorResumed { fault } => self.log_text(
                layout::EVENTS,
                fault.resumed_s.unwrap_or(fault.detected_s),
                "INFO",
                format!(
                    "sensor(s) {:?} trusted again: {}",
                    fault.sensors, fault.cause
                ),
            ),
            PipelineEvent::Localized {
                segment,
                localization,
            } => {
                let t_s = localization.available_s.unwrap_or(self.last_detection_s);
                self.log_text(
                    layout::EVENTS,
                    t_s,
                    "WARN",
                    format!("segment {segment}: {}", describe_localization(localization)),
                );
                let r = self.log_posteriors(t_s, *segment, localization);
                self.keep(r);
                self.localized.push(Localized {
                    segment: *segment,
                    disk: localization.disk,
                });
                let r = self.log_estimate_shape(
                    t_s,
                    *segment,
                    localization.disk,
                    localization.no_contact,
                );
                self.keep(r);
            }
        }
    }

    /// The posteriors still gathering at `t_s`, drawn where their answers will be: scrubbing
    /// the timeline shows them sharpen up to the answer.
    pub(super) fn log_beliefs(
        &mut self,
        t_s: f64,
        beliefs: &[(usize, crate::localize::Localization)],
    ) -> Result<(), RerunError> {
        beliefs
            .iter()
            .try_for_each(|(segment, belief)| self.log_posteriors(t_s, *segment, belief))
    }

    /// A localization's posterior over the segment's disks and, where it has one, the arm's.
    fn log_posteriors(
        &mut self,
        t_s: f64,
        segment: usize,
        l: &crate::localize::Localization,
    ) -> Result<(), RerunError> {
        self.set_time(t_s);
        if !l.posterior.is_empty() {
            self.rec
                .log(
                    layout::posterior_path(segment),
                    &::rerun::BarChart::new(layout::posterior_bars(l)),
                )
                .map_err(RerunError::log)?;
        }
        if !l.segment_posterior.is_empty() {
            self.rec
                .log(
                    layout::ARM_POSTERIOR,
                    &::rerun::BarChart::new(l.segment_posterior.clone()),
                )
                .map_err(RerunError::log)?;
        }
        Ok(())
    }

    /// The highlight of the localized disk: its shape now, its pose at once (from the last
    /// snapshot in a run, from the model at the newest ψ in a replay) and with every pose after.
    fn log_estimate_shape(
        &mut self,
        t_s: f64,
        segment: usize,
        disk: usize,
        no_contact: Option<f64>,
    ) -> Result<(), RerunError> {
        let Some(robot) = &self.robot else {
            return Ok(());
        };
        self.set_time(t_s);
        shapes::log_estimate(&self.rec, robot, segment, disk, no_contact)?;
        let pose = if self.simulated {
            self.disks
                .get(segment - 1)
                .and_then(|d| d.get(disk))
                .copied()
        } else {
            let base = self
                .frames
                .at(t_s)
                .and_then(|b| b.get(segment - 1).copied().flatten());
            let psi = self.psi.get(segment - 1).copied();
            match (base, psi) {
                (Some(b), Some(p)) => {
                    frames::model_disk_in_base(&robot.segments[segment - 1], p, disk).map(|l| b * l)
                }
                _ => None,
            }
        };
        if let Some(pose) = pose {
            self.tracks.pose(&self.rec, layout::ESTIMATE, t_s, &pose)?;
        }
        Ok(())
    }
}

/// A localization for the event log: the disk and σ, and where the localizer gives them its
/// probability, that of no contact, its posterior over d_1 … d_N and its force.
pub(super) fn describe_localization(l: &crate::localize::Localization) -> String {
    let mut text = format!(
        "localized at disk {} (σ = {:.1} mm)",
        l.disk,
        l.sigma_m * 1e3
    );
    if let Some(p) = l.probability {
        text += &format!(", probability {p:.2}");
    }
    if let Some(p) = l.no_contact {
        text += &format!(", no contact {p:.2}");
    }
    if !l.posterior.is_empty() {
        let cells: Vec<String> = l.posterior.iter().map(|p| format!("{p:.2}")).collect();
        text += &format!(", posterior d_1 … d_N [{}]", cells.join(" "));
    }
    if let Some((none, segments)) = l.segment_posterior.split_first() {
        let cells: Vec<String> = segments.iter().map(|p| format!("{p:.2}")).collect();
        text += &format!(
            ", arm: no contact {none:.2}, segments 1 … n [{}]",
            cells.join(" ")
        );
    }
    if let Some(f) = l.force_n {
        let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
        text += &format!(", force {norm:.3} N");
    }
    text
}

/// One line on a sensor fault: its cause and what it masks.
pub(super) fn describe_fault(fault: &crate::pipeline::SensorFault) -> String {
    format!(
        "{} (since {:.3} s); sensor(s) {:?} masked",
        fault.cause, fault.since_s, fault.sensors
    )
}
