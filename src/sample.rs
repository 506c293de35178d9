//! One time sample of what the pipeline consumes: the commanded configuration and its rate for
//! every segment, and each tracker's measured pose (or a dropout). The same type comes from a
//! replayed log or from the simulator's virtual trackers (and, in simulation, its load cells).

use crate::math::Iso3;

/// Configuration of one segment, ψ_k = (θ_L, δ) in rad, in the paper's convention
/// (θ_L = θ0 = π/2 is straight).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Psi {
    pub theta_l: f64,
    pub delta: f64,
}

impl Psi {
    /// ψ of every segment from degrees written as people write them, θ_L1, δ1, θ_L2, δ2, …
    /// (a scene's `psi_start_deg`, `axode shape --psi-deg`, the paper's Section VIII); a
    /// trailing odd value is ignored (callers check the count, with their own message).
    ///
    /// # Examples
    /// ```
    /// use axode::sample::Psi;
    /// let psi = Psi::from_deg_pairs(&[90.0, 0.0, 45.0, -90.0]);
    /// assert_eq!(psi.len(), 2);
    /// assert_eq!(psi[0], Psi { theta_l: std::f64::consts::FRAC_PI_2, delta: 0.0 });
    /// assert_eq!(psi[1].delta, -std::f64::consts::FRAC_PI_2);
    /// ```
    pub fn from_deg_pairs(deg: &[f64]) -> Vec<Psi> {
        deg.chunks_exact(2)
            .map(|c| Psi {
                theta_l: c[0].to_radians(),
                delta: c[1].to_radians(),
            })
            .collect()
    }

    /// Why the `i`-th number (0-based) of a `[θ_L1, δ1, θ_L2, δ2, …]` command in degrees is no
    /// command, or `None` when it is one: θ_L within [θ_0 − MAX_BEND_DEG, θ_0 + MAX_BEND_DEG]
    /// (θ_0 = 90°, straight), |δ| ≤ [`MAX_DELTA_DEG`].
    ///
    /// # Examples
    /// ```
    /// use axode::sample::Psi;
    /// assert_eq!(Psi::deg_pair_problem(0, 45.0), None);
    /// assert!(Psi::deg_pair_problem(2, 300.0).unwrap().contains("θ_L of segment 2"));
    /// assert!(Psi::deg_pair_problem(3, 1e308).unwrap().contains("δ of segment 2"));
    /// assert!(Psi::deg_pair_problem(1, f64::NAN).is_some());
    /// ```
    pub fn deg_pair_problem(i: usize, deg: f64) -> Option<String> {
        let segment = i / 2 + 1;
        let got = crate::text_pos::shown(deg);
        let within = if i % 2 == 0 {
            (90.0 - deg).abs() <= MAX_BEND_DEG
        } else {
            deg.abs() <= MAX_DELTA_DEG
        };
        if within {
            None
        } else if i % 2 == 0 {
            Some(format!(
                "θ_L of segment {segment} must be within [{}, {}]° (a segment bends at most \
                 {MAX_BEND_DEG}° from straight, θ_L = 90°), got {got}°",
                90.0 - MAX_BEND_DEG,
                90.0 + MAX_BEND_DEG
            ))
        } else {
            Some(format!(
                "δ of segment {segment} must be within ±{MAX_DELTA_DEG}°, got {got}°"
            ))
        }
    }
}

/// Largest bend a commanded ψ may ask of a segment, degrees: |θ_0 − θ_L| ≤ half a turn
/// (docs/design.md, the paper's angle convention; as the controller's correction limit).
pub const MAX_BEND_DEG: f64 = 180.0;

/// Largest |δ| a commanded ψ may give, degrees: two turns, room for a sweep that winds past
/// ±360° and none for a number that is no angle.
pub const MAX_DELTA_DEG: f64 = 720.0;

/// Rate of one segment's configuration, ψ̇_k = (θ̇_L, δ̇) in rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PsiDot {
    pub theta_l_dot: f64,
    pub delta_dot: f64,
}

/// The joints of the robot's base (seed 001's Section III-C): the insertion d along the world's
/// z axis and the roll φ about it. Zero for a robot whose base does not move (every robot without
/// a `[base]` table), so that such a robot's ψ is what it always was.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BaseJoints {
    /// Insertion d, m.
    pub insertion_m: f64,
    /// Roll φ, rad.
    pub roll_rad: f64,
}

impl BaseJoints {
    /// The pose of the robot's base {B_1} in the world {W}: T = Tz(d)·Rz(φ) (seed 001's
    /// T_1b^w of eq 6; the identity for a fixed base).
    pub fn pose(&self) -> Iso3 {
        if *self == Self::default() {
            // Exactly the identity: a fixed base's frames are what they always were, bit for bit.
            return Iso3::identity();
        }
        crate::math::iso3(
            &crate::math::Vec3::new(0.0, 0.0, self.insertion_m),
            &crate::math::rot_z(self.roll_rad),
        )
    }

    /// `pose` (in {B_1}) carried into {W} by these joints, [`Self::pose`]` · pose`; `pose`
    /// itself, bit for bit, on a fixed base (so a fixed base's placements and drawings are what
    /// they always were).
    pub fn carry(&self, pose: Iso3) -> Iso3 {
        if *self == Self::default() {
            pose
        } else {
            self.pose() * pose
        }
    }
}

/// The rates of the base joints, ḋ in m/s and φ̇ in rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BaseRates {
    pub insertion_m_s: f64,
    pub roll_rad_s: f64,
}

/// One sample of the stream.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Sample time, s.
    pub t_s: f64,
    /// Commanded ψ_k, index k − 1 for segment k.
    pub psi: Vec<Psi>,
    /// Commanded ψ̇_k, index k − 1 for segment k.
    pub psi_dot: Vec<PsiDot>,
    /// The commanded base joints d, φ (seed 001's full ψ = [d, φ, θ1, δ1, …]); zero for a fixed
    /// base and in a replayed log without the `base.*` columns.
    pub base: BaseJoints,
    /// Their commanded rates.
    pub base_dot: BaseRates,
    /// Measured pose of sensor s (index s: 0 = base, k = end disk of segment k) in the
    /// tracker frame, m; `None` is a dropout or a sensor that is not mounted.
    pub sensors: Vec<Option<Iso3>>,
    /// The tracker's distortion indicator of sensor s (index s), as an equivalent position
    /// error, m (trakSTAR's quality number, Aurora's indicator value); empty, or `None` for a
    /// sensor, where the tracker or the log gives none.
    pub indicators: Vec<Option<f64>>,
    /// The load cells' readings delivered since the previous sample (by this sample's
    /// delivery), oldest first; empty where no load cells are mounted (every replayed log).
    pub load_cells: Vec<LoadCellReading>,
}

/// One reading of the in-line load cells: every actuation line's tension at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCellReading {
    /// Acquisition instant, s.
    pub t_s: f64,
    /// Tension of every actuation line at its actuation unit, N (negative: a backbone pushes),
    /// in the robot file's order: segment 1's lines first, each segment's in index order (the
    /// order of `kinematics::jacobian_q_psi`'s rows).
    pub tension_n: Vec<f64>,
    /// The ψ the actuation unit was commanded to when the reading was taken, where a controller
    /// corrects the desired ψ the sample carries (the tiered controller); empty where the
    /// command is the sample's ψ and ψ̇ (open loop, task-space control).
    pub psi_actuated: Vec<Psi>,
}
