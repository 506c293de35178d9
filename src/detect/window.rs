//! The detection-window logic of Algorithm 1 (eqs 27–28), with the window Q in seconds.

/// A latched detection.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Detection {
    /// First instant of the window (t_c: first μ > ε with the gate open), in the time the
    /// estimate describes, s. Algorithm 2 starts here.
    pub window_start_t_s: f64,
    /// When that first over-threshold estimate was available, s.
    pub window_start_available_s: f64,
    /// Instant the window completed (t_f), in estimate time, s.
    pub detected_t_s: f64,
    /// When the detection was known: the newest sample behind it, s. Latency counts from here.
    pub detected_available_s: f64,
}

/// What one step did to the window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindowEvent {
    Started,
    /// μ fell to ε or the gate closed before Q elapsed.
    Reset,
    Detected(Detection),
}

/// Algorithm 1's counter c and flag d, over time instead of sample counts: a detection needs
/// every estimate from t_c to t_c + Q to be over threshold with the gate open. Dropouts (no
/// estimate) neither count nor reset.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionWindow {
    q_s: f64,
    started: Option<(f64, f64)>,
    detected: Option<Detection>,
}

impl DetectionWindow {
    pub fn new(q_s: f64) -> Self {
        Self {
            q_s,
            started: None,
            detected: None,
        }
    }

    pub fn q_s(&self) -> f64 {
        self.q_s
    }

    pub fn detection(&self) -> Option<Detection> {
        self.detected
    }

    /// Is a window open (started, not yet detected)?
    pub fn is_open(&self) -> bool {
        self.started.is_some() && self.detected.is_none()
    }

    /// One estimate: `over` is `None` when the gate is closed (‖ω‖ ≤ ζ or μ undefined),
    /// otherwise whether μ > ε.
    pub fn step(&mut self, t_s: f64, available_s: f64, over: Option<bool>) -> Option<WindowEvent> {
        if self.detected.is_some() {
            return None;
        }
        match over {
            Some(true) => {
                let (t_c, avail_c) = match self.started {
                    Some(start) => start,
                    None => {
                        self.started = Some((t_s, available_s));
                        if self.q_s > 0.0 {
                            return Some(WindowEvent::Started);
                        }
                        (t_s, available_s)
                    }
                };
                // A hair of slack so that Q = 0.5 s at 40 Hz completes on the 21st sample
                // despite float sample times.
                if t_s - t_c >= self.q_s - 1e-9 {
                    let d = Detection {
                        window_start_t_s: t_c,
                        window_start_available_s: avail_c,
                        detected_t_s: t_s,
                        detected_available_s: available_s,
                    };
                    self.detected = Some(d);
                    return Some(WindowEvent::Detected(d));
                }
                None
            }
            _ => self.started.take().map(|_| WindowEvent::Reset),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs a μ sequence at 40 Hz (None = gate closed) through a window with ε = 8 mm.
    fn run(mus: &[Option<f64>], q_s: f64) -> (Vec<Option<WindowEvent>>, Option<Detection>) {
        let mut w = DetectionWindow::new(q_s);
        let events = mus
            .iter()
            .enumerate()
            .map(|(i, mu)| {
                let t = i as f64 * 0.025;
                w.step(t, t, mu.map(|m| m > 0.008))
            })
            .collect();
        (events, w.detection())
    }

    #[test]
    fn a_full_window_over_threshold_detects_after_q() {
        let mut mus = vec![Some(0.001); 10];
        mus.extend(vec![Some(0.02); 30]);
        let (events, det) = run(&mus, 0.5);
        assert_eq!(events[10], Some(WindowEvent::Started));
        let det = det.unwrap();
        assert!((det.window_start_t_s - 0.25).abs() < 1e-12);
        // 0.5 s after 0.25 s is the 21st over-threshold sample, index 30.
        assert!((det.detected_t_s - 0.75).abs() < 1e-12);
        assert!(matches!(events[30], Some(WindowEvent::Detected(_))));
        assert!(events[31..].iter().all(Option::is_none), "detections latch");
    }

    #[test]
    fn a_dip_resets_the_window() {
        let mut mus = vec![Some(0.02); 15];
        mus.push(Some(0.005));
        mus.extend(vec![Some(0.02); 25]);
        let (events, det) = run(&mus, 0.5);
        assert_eq!(events[0], Some(WindowEvent::Started));
        assert_eq!(events[15], Some(WindowEvent::Reset));
        assert_eq!(events[16], Some(WindowEvent::Started));
        let det = det.unwrap();
        assert!((det.window_start_t_s - 0.4).abs() < 1e-12);
        assert!((det.detected_t_s - 0.9).abs() < 1e-12);
    }

    #[test]
    fn below_zeta_nothing_counts_and_the_window_resets() {
        // Gate closed for all of a huge μ: nothing happens.
        let (events, det) = run(&vec![None; 60], 0.5);
        assert!(events.iter().all(Option::is_none));
        assert!(det.is_none());
        // Gate closing mid-window resets it; over-threshold samples while closed do not count.
        let mut mus = vec![Some(0.02); 10];
        mus.extend(vec![None; 30]);
        mus.extend(vec![Some(0.02); 10]);
        let (events, det) = run(&mus, 0.5);
        assert_eq!(events[10], Some(WindowEvent::Reset));
        assert!(
            det.is_none(),
            "10 + 10 samples span less than Q either side of the gap"
        );
    }

    #[test]
    fn q_zero_detects_on_the_first_sample_over_threshold() {
        let (events, det) = run(&[Some(0.001), Some(0.02)], 0.0);
        assert!(matches!(events[1], Some(WindowEvent::Detected(_))));
        assert!((det.unwrap().detected_t_s - 0.025).abs() < 1e-12);
    }

    #[test]
    fn exactly_at_threshold_is_not_over() {
        let (_, det) = run(&vec![Some(0.008); 40], 0.1);
        assert!(det.is_none());
    }
}
