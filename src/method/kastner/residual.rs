//! The free-motion model's residual at a load-cell reading: what `kastner` scores, and what its
//! calibration (`examples/calibrate_kastner.rs`) measures the noise of.

use std::collections::VecDeque;

use nalgebra::DVector;

use crate::kinematics::{elastic_gradient, line_generalized_force, CapstanLines};
use crate::robot::Robot;
use crate::sample::{LoadCellReading, Psi, Sample};

/// Q_C of eq 5, quasi-statically: the generalized force the measured tensions leave unexplained
/// by the robot file's statics at the commanded ψ (2n entries, N·m/rad), over ideal lines or
/// over lines whose friction the commanded motion moves along (`line_friction = robot`).
pub struct LineResidual {
    friction: Option<CapstanLines>,
    /// The segments' stiffness as identified in free motion, where the model identifies it.
    stiffness: Option<StiffnessId>,
}

impl LineResidual {
    /// Ideal lines with `presliding_m` `None`; else the capstan model with that presliding
    /// length, m.
    pub fn new(robot: &Robot, presliding_m: Option<f64>) -> Self {
        Self {
            friction: presliding_m.map(|x_s| CapstanLines::new(robot, x_s)),
            stiffness: None,
        }
    }

    /// The same, with each segment's bending stiffness identified from the readings older than
    /// `guard_s` while no alarm holds it, the model corrected where the identified stiffness
    /// moves segment k's residual by more than `band_n_m[k]` ([`StiffnessId`]).
    pub fn identifying(self, robot: &Robot, guard_s: f64, band_n_m: &[f64]) -> Self {
        Self {
            stiffness: Some(StiffnessId::new(robot, guard_s, band_n_m)),
            ..self
        }
    }

    /// Stops the identification at the alarm at `t_s`: no reading later than `guard_s` before
    /// it is taken in, until [`LineResidual::resume`].
    pub fn hold_at(&mut self, t_s: f64) {
        if let Some(id) = &mut self.stiffness {
            id.until_s = id.until_s.min(t_s);
        }
    }

    /// Takes readings in again (an alarm that was dropped).
    pub fn resume(&mut self) {
        if let Some(id) = &mut self.stiffness {
            id.until_s = f64::INFINITY;
        }
    }

    /// What the identified stiffness added to the last reading's residual ([`LineResidual::at`]),
    /// per entry (`None` where nothing is identified).
    pub fn correction(&self) -> Option<DVector<f64>> {
        let id = self.stiffness.as_ref()?;
        Some(DVector::from_fn(2 * id.excess.len(), |i, _| match i % 2 {
            0 => soft_band(id.excess[i / 2], id.band_n_m[i / 2]),
            _ => 0.0,
        }))
    }

    /// The last reading's residual `q_c` (from [`LineResidual::at`]) as a force is read off it:
    /// the identified stiffness's correction whole where it is beyond the band.
    pub fn for_force(&self, q_c: &DVector<f64>) -> DVector<f64> {
        match &self.stiffness {
            Some(id) => id.for_force(q_c),
            None => q_c.clone(),
        }
    }

    /// The commanded ψ at `reading` ([`commanded_at`]) and Q_C there. Readings must
    /// come in time order: the lines' friction state moves with them.
    pub fn at(
        &mut self,
        robot: &Robot,
        sample: &Sample,
        reading: &LoadCellReading,
    ) -> (Vec<Psi>, DVector<f64>) {
        let psi = commanded_at(sample, reading);
        let elastic = elastic_gradient(robot, &psi, &[]);
        let lines = match &mut self.friction {
            None => line_generalized_force(robot, &psi, &reading.tension_n),
            Some(lines) => {
                lines.slide_to(robot, &psi);
                lines.generalized_force(robot, &psi, &sample.psi_dot, &reading.tension_n)
            }
        };
        let q_c = match &mut self.stiffness {
            None => elastic + lines,
            Some(id) => id.residual(reading.t_s, elastic, lines),
        };
        (psi, q_c)
    }

    /// The mean Q_C over the sample's readings (`None` without any).
    pub fn mean(&mut self, robot: &Robot, sample: &Sample) -> Option<DVector<f64>> {
        let readings: Vec<DVector<f64>> = sample
            .load_cells
            .iter()
            .map(|r| self.at(robot, sample, r).1)
            .collect();
        mean_of(readings.iter())
    }
}

/// Each segment's bending stiffness, identified while the robot moves free. The model's elastic
/// generalized force is linear in it (θ_L entries only, `elastic_gradient`), so the factor s_k
/// on the model robot's EI that leaves the least residual s_k g_k + b_k (b the lines' part) over
/// the readings so far is the least-squares s_k = −Σ g_k b_k / Σ g_k², with a weak prior at 1.
/// A reading is taken in only once it is `guard_s` old, so the first readings of a contact are
/// not explained away as stiffness before the alarm they raise stops the identification.
///
/// The load cells' bias leaves a standing residual that a factor fitted through the origin takes
/// for stiffness where g_k is small (8 % on segment 3 of bajo2012 at its pre-roll bend), and the
/// change attribution is sensitive to such a factor's share of the motion's Δg. So the
/// correction (s_k − 1) g_k is applied only beyond a band the file's stiffness stays within, and
/// soft ([`soft_band`]): the residual is continuous in s_k and in the pose, and exactly the file's
/// model where the file is right. A force read off the residual takes the correction whole once
/// it is beyond the band ([`LineResidual::for_force`]): the band's share would bias it, and a
/// force read once has no derivative a step could trip (docs/methods.md, "`kastner-staged`'s
/// stiffness").
struct StiffnessId {
    guard_s: f64,
    /// Per segment, N·m/rad.
    band_n_m: Vec<f64>,
    /// Per segment: the prior's weight plus Σ g², and the prior's weight less Σ g·b, N²m²/rad².
    gg: Vec<f64>,
    gb: Vec<f64>,
    /// Per segment: gb/gg, within [`FACTOR_RANGE`].
    factor: Vec<f64>,
    /// Per segment: the factor's change of the last reading's residual, (s_k − 1) g_k, N·m/rad
    /// (the residual took its [`soft_band`] share).
    excess: Vec<f64>,
    /// Readings not yet `guard_s` old: (instant, g, b) of the θ_L entries.
    young: VecDeque<(f64, Vec<f64>, Vec<f64>)>,
    /// No reading after `until_s − guard_s` is taken in, s.
    until_s: f64,
}

/// The prior: as much weight as one reading at this bend, rad (1°: a fraction of any bend
/// the trajectories hold, so the readings decide within a few samples).
const PRIOR_BEND_RAD: f64 = 0.0175;
/// A factor outside this is no stiffness error but a model that does not hold (a load the
/// identification could not keep out).
const FACTOR_RANGE: (f64, f64) = (0.25, 4.0);

impl StiffnessId {
    fn new(robot: &Robot, guard_s: f64, band_n_m: &[f64]) -> Self {
        let n = robot.n_segments();
        let w: Vec<f64> = robot
            .segments
            .iter()
            .map(|s| (s.bending_stiffness_n_m2 / s.length_m * PRIOR_BEND_RAD).powi(2))
            .collect();
        Self {
            guard_s,
            band_n_m: (0..n)
                .map(|k| band_n_m.get(k).copied().unwrap_or(0.0))
                .collect(),
            gg: w.clone(),
            gb: w,
            factor: vec![1.0; n],
            excess: vec![0.0; n],
            young: VecDeque::new(),
            until_s: f64::INFINITY,
        }
    }

    /// Q_C at the reading at `t_s` with the factors identified so far; keeps the reading.
    fn residual(&mut self, t_s: f64, elastic: DVector<f64>, lines: DVector<f64>) -> DVector<f64> {
        let n = self.factor.len();
        let ripe = t_s.min(self.until_s) - self.guard_s + 1e-9;
        while let Some((t, g, b)) = self.young.front() {
            if *t > t_s - self.guard_s + 1e-9 {
                break;
            }
            if *t <= ripe {
                for k in 0..n {
                    self.gg[k] += g[k] * g[k];
                    self.gb[k] -= g[k] * b[k];
                }
            }
            self.young.pop_front();
        }
        for k in 0..n {
            self.factor[k] = (self.gb[k] / self.gg[k]).clamp(FACTOR_RANGE.0, FACTOR_RANGE.1);
        }
        if t_s <= self.until_s {
            let theta = |v: &DVector<f64>| (0..n).map(|k| v[2 * k]).collect::<Vec<f64>>();
            self.young.push_back((t_s, theta(&elastic), theta(&lines)));
        }
        let mut q_c = &elastic + lines;
        for k in 0..n {
            self.excess[k] = (self.factor[k] - 1.0) * elastic[2 * k];
            let correction = soft_band(self.excess[k], self.band_n_m[k]);
            if correction != 0.0 {
                q_c[2 * k] += correction;
            }
        }
        q_c
    }

    /// `q_c`, the last reading's residual, as a force is read off it: the band's share of the
    /// correction added back where the correction started.
    fn for_force(&self, q_c: &DVector<f64>) -> DVector<f64> {
        let mut q = q_c.clone();
        for (k, (&e, &band)) in self.excess.iter().zip(&self.band_n_m).enumerate() {
            let more = whole_beyond_band(e, band) - soft_band(e, band);
            if more != 0.0 {
                q[2 * k] += more;
            }
        }
        q
    }
}

/// What of `excess` (the identified stiffness's change of the residual) the residual takes: what
/// is beyond `band`, soft (continuous in the pose and the factor, so eq 12's derivative sees no
/// step).
fn soft_band(excess: f64, band: f64) -> f64 {
    let beyond = excess.abs() - band;
    if beyond > 0.0 {
        beyond.copysign(excess)
    } else {
        0.0
    }
}

/// What the force read off a residual takes: all of `excess` beyond `band` (the band's share too:
/// a force is read once and has no derivative to jump), none of it within.
fn whole_beyond_band(excess: f64, band: f64) -> f64 {
    if excess.abs() > band {
        excess
    } else {
        0.0
    }
}

/// The ψ the actuators held at `reading`: the command it carries where a controller corrected
/// the desired ψ, else the sample's ψ moved on by its ψ̇ to the reading's instant.
fn commanded_at(sample: &Sample, reading: &LoadCellReading) -> Vec<Psi> {
    if !reading.psi_actuated.is_empty() {
        return reading.psi_actuated.clone();
    }
    let dt = reading.t_s - sample.t_s;
    sample
        .psi
        .iter()
        .zip(&sample.psi_dot)
        .map(|(p, d)| Psi {
            theta_l: p.theta_l + d.theta_l_dot * dt,
            delta: p.delta + d.delta_dot * dt,
        })
        .collect()
}

/// The mean of residuals (`None` of none).
pub(super) fn mean_of<'a>(
    q_c: impl ExactSizeIterator<Item = &'a DVector<f64>>,
) -> Option<DVector<f64>> {
    let n = q_c.len();
    let sum = q_c.fold(None, |s: Option<DVector<f64>>, q| {
        Some(s.map_or_else(|| q.clone(), |s| s + q))
    })?;
    Some(sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::super::fit::bent_bajo2012;
    use super::*;
    use crate::kinematics::jacobian_q_psi;
    use crate::sample::PsiDot;

    /// The identified factors of a model that identifies its stiffness.
    fn factor(lines: &LineResidual) -> &[f64] {
        &lines.stiffness.as_ref().expect("identifying").factor
    }

    /// Under a controller that corrects ψ_d the lines hold the corrected command, which the
    /// reading carries: the tensions that hold it leave no residual there, and would leave one
    /// at the sample's desired ψ.
    #[test]
    fn a_reading_s_own_command_is_where_the_lines_are() {
        let (robot, psi_cmd) = bent_bajo2012();
        let j = jacobian_q_psi(&robot, &psi_cmd);
        let pinv = j.transpose().pseudo_inverse(1e-12).unwrap();
        let tau = &pinv * (-elastic_gradient(&robot, &psi_cmd, &[]));
        let psi_d: Vec<Psi> = psi_cmd
            .iter()
            .map(|p| Psi {
                theta_l: p.theta_l + 0.03,
                delta: p.delta,
            })
            .collect();
        let mut reading = LoadCellReading {
            t_s: 1.0,
            tension_n: tau.as_slice().to_vec(),
            psi_actuated: psi_cmd.clone(),
        };
        let sample = Sample {
            t_s: 1.0,
            psi_dot: vec![PsiDot::default(); psi_d.len()],
            psi: psi_d,
            base: Default::default(),
            base_dot: Default::default(),
            sensors: Vec::new(),
            indicators: Vec::new(),
            load_cells: Vec::new(),
        };
        let mut lines = LineResidual::new(&robot, None);
        let (psi, q_c) = lines.at(&robot, &sample, &reading);
        assert_eq!(psi, psi_cmd);
        assert!(q_c.norm() < 1e-12, "{q_c}");
        reading.psi_actuated.clear();
        let (psi, q_c) = lines.at(&robot, &sample, &reading);
        assert_eq!(psi, sample.psi);
        assert!(q_c.norm() > 1e-3, "{q_c}");
    }

    /// The residual takes what is beyond the band, continuously; a force takes all of it once
    /// beyond.
    #[test]
    fn the_band_is_soft_for_the_residual_and_whole_for_the_force() {
        let band = 2e-4;
        assert_eq!(soft_band(1.5e-4, band), 0.0);
        assert_eq!(soft_band(-2e-4, band), 0.0);
        assert!((soft_band(-5e-4, band) + 3e-4).abs() < 1e-18);
        assert!((soft_band(9e-4, band) - 7e-4).abs() < 1e-18);
        for side in [-1.0, 1.0] {
            let (below, above) = (side * band * (1.0 - 1e-9), side * band * (1.0 + 1e-9));
            assert!((soft_band(below, band) - soft_band(above, band)).abs() < 1e-12);
            assert_eq!(whole_beyond_band(below, band), 0.0);
            assert_eq!(whole_beyond_band(above, band), above);
        }
    }

    /// Lines that hold ψ against a robot 30 % softer than the model's: the identification
    /// finds the factor (up to its weak prior) once the readings are `guard_s` old, the
    /// residual then vanishes, and from an alarm on a load the lines take up is left as
    /// residual, not explained away as stiffness.
    #[test]
    fn the_stiffness_is_identified_in_free_motion_and_held_from_the_alarm() {
        let (robot, psi) = bent_bajo2012();
        let j = jacobian_q_psi(&robot, &psi);
        let pinv = j.transpose().pseudo_inverse(1e-12).unwrap();
        let softer = robot.with_stiffness_scaled(0.7);
        let tau_free = &pinv * (-elastic_gradient(&softer, &psi, &[]));
        let sample = Sample {
            t_s: 0.0,
            psi_dot: vec![PsiDot::default(); psi.len()],
            psi: psi.clone(),
            base: Default::default(),
            base_dot: Default::default(),
            sensors: Vec::new(),
            indicators: Vec::new(),
            load_cells: Vec::new(),
        };
        let reading = |t_s: f64, tau: &DVector<f64>| LoadCellReading {
            t_s,
            tension_n: tau.as_slice().to_vec(),
            psi_actuated: psi.clone(),
        };
        let guard_s = 0.5;
        let band_n_m = [1e-4; 3];
        let mut lines = LineResidual::new(&robot, None).identifying(&robot, guard_s, &band_n_m);
        let dt = 1e-3;
        let mut t = 0.0;
        // Before any reading is guard_s old the model is the file's: the softer robot's lines
        // leave a residual.
        let (_, q_c) = lines.at(&robot, &sample, &reading(t, &tau_free));
        assert!(q_c.norm() > 1e-3, "{q_c}");
        while t < 1.0 {
            t += dt;
            lines.at(&robot, &sample, &reading(t, &tau_free));
        }
        for f in factor(&lines) {
            assert!((f - 0.7).abs() < 1e-3, "{f}");
        }
        // What is left is the band, on each θ_L entry, toward the softer robot's side; a force
        // reads the residual with all of the correction.
        let (_, q_c) = lines.at(&robot, &sample, &reading(t, &tau_free));
        let at_file = elastic_gradient(&robot, &psi, &[]) + j.transpose() * &tau_free;
        for k in 0..3 {
            assert!(at_file[2 * k].abs() > band_n_m[k], "{at_file}");
            let want = band_n_m[k].copysign(at_file[2 * k]);
            let tolerance = 1e-3 * at_file[2 * k].abs();
            assert!(
                (q_c[2 * k] - want).abs() < tolerance,
                "segment {}: {} against {want}",
                k + 1,
                q_c[2 * k]
            );
            assert!(q_c[2 * k + 1].abs() < 1e-9);
        }
        assert!(
            lines.for_force(&q_c).norm() < 1e-5,
            "{}",
            lines.for_force(&q_c)
        );
        // What the correction added is the residual at the file's model less this one.
        let added = lines.correction().unwrap();
        assert!((&at_file + &added - &q_c).norm() < 1e-15, "{added}");
        assert!(LineResidual::new(&robot, None).correction().is_none());
        // A contact at the alarm: the lines take up a generalized force on segment 2's bend.
        lines.hold_at(t);
        let held = factor(&lines).to_vec();
        let mut load = DVector::zeros(6);
        load[2] = 2e-3;
        let tau_loaded = &tau_free + &pinv * &load;
        for _ in 0..2000 {
            t += dt;
            lines.at(&robot, &sample, &reading(t, &tau_loaded));
        }
        assert_eq!(factor(&lines), held.as_slice());
        let (_, q_loaded) = lines.at(&robot, &sample, &reading(t, &tau_loaded));
        assert!((&q_loaded - &q_c - &load).norm() < 1e-9, "{q_loaded}");
        // Resumed (the alarm was dropped), the load is taken for stiffness once guard_s old.
        lines.resume();
        for _ in 0..2000 {
            t += dt;
            lines.at(&robot, &sample, &reading(t, &tau_loaded));
        }
        assert!(factor(&lines)[1] != held[1]);
    }
}
