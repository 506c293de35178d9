//! The decoupling test's result (seed 001, Table II): how far the segments that were not
//! actuated bent while one segment was.

/// One step of the test as the run measured it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CouplingStep {
    /// The measurement instant (the end of the step's hold), s.
    pub t_s: f64,
    /// The actuated segment (1-based).
    pub segment: usize,
    /// Its commanded bend θ = π/2 − θ_L, degrees.
    pub commanded_bend_deg: f64,
    /// Its bend as the simulated disks have it, degrees.
    pub achieved_bend_deg: f64,
    /// The largest bend among the other segments, degrees: the seed's coupling error.
    pub coupling_deg: f64,
}

/// The whole test (`decoupling` in a trial's JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Decoupling {
    /// The largest coupling of any step, degrees (seed 001: 1.15°).
    pub max_coupling_deg: f64,
    /// The mean coupling over the steps of each actuated segment, degrees, index k − 1 (seed
    /// 001: 0.98° with the proximal segment actuated, 1.04° with the distal one); `null` for a
    /// segment the test never actuated.
    pub mean_coupling_deg: Vec<Option<f64>>,
    pub steps: Vec<CouplingStep>,
}

impl Decoupling {
    /// The summary of `steps` on a robot of `n_segments`; `None` when no step was measured
    /// (the trial ended first).
    pub fn of(steps: Vec<CouplingStep>, n_segments: usize) -> Option<Self> {
        let max_coupling_deg = steps.iter().map(|s| s.coupling_deg).reduce(f64::max)?;
        let mean_coupling_deg = (1..=n_segments)
            .map(|k| {
                let c: Vec<f64> = steps
                    .iter()
                    .filter(|s| s.segment == k)
                    .map(|s| s.coupling_deg)
                    .collect();
                (!c.is_empty()).then(|| c.iter().sum::<f64>() / c.len() as f64)
            })
            .collect();
        Some(Self {
            max_coupling_deg,
            mean_coupling_deg,
            steps,
        })
    }
}

impl Decoupling {
    /// The readable report: one line per step, then the summary.
    pub fn to_text(&self) -> String {
        let mut out = String::from("decoupling (bend of the other segments while one bends):\n");
        for s in &self.steps {
            out += &format!(
                "  {:>6.2} s  segment {} commanded {:>5.1}°, bent {:>5.1}°, coupling {:.2}°\n",
                s.t_s, s.segment, s.commanded_bend_deg, s.achieved_bend_deg, s.coupling_deg
            );
        }
        let means: Vec<String> = self
            .mean_coupling_deg
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.map(|m| format!("segment {} actuated {m:.2}°", i + 1)))
            .collect();
        out += &format!(
            "  max coupling {:.2}°; mean {}\n",
            self.max_coupling_deg,
            means.join(", ")
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(segment: usize, coupling_deg: f64) -> CouplingStep {
        CouplingStep {
            t_s: 0.0,
            segment,
            commanded_bend_deg: 10.0,
            achieved_bend_deg: 10.0,
            coupling_deg,
        }
    }

    #[test]
    fn the_summary_takes_the_largest_coupling_and_each_cases_mean() {
        let d = Decoupling::of(vec![step(1, 0.5), step(1, 1.5), step(2, 0.25)], 3).unwrap();
        assert_eq!(d.max_coupling_deg, 1.5);
        assert_eq!(d.mean_coupling_deg, vec![Some(1.0), Some(0.25), None]);
        assert!(Decoupling::of(Vec::new(), 2).is_none());
    }
}
