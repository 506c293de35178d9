//! The immutable robot description, in SI units, as the rest of axode uses it.
//!
//! Frames and numbering follow docs/design.md: segment k = 1..n is `segments[k - 1]`; disk j of a
//! segment (j = 1..N) sits at arc length σ = j·L/N along its backbone, j = N is the end disk and
//! "disk 0" is the segment's base (the previous end disk); sensor 0 is on the base of the robot,
//! sensor k on the end disk of segment k.

use std::path::Path;

use crate::math::Iso3;

use super::error::RobotError;

/// A multi-segment continuum robot: rigid disks on elastic backbones, actuated by backbones or
/// tendons, watched by electromagnetic trackers.
///
/// Built only by [`Robot::load`] / [`Robot::from_toml_str`], which validate it, so code that
/// receives a `Robot` may rely on every invariant documented on its fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Short name, by convention the robot file's stem (`bajo2012`); never empty.
    pub name: String,
    /// One line for people (reports, viewer titles); may be empty.
    pub description: String,
    /// Segments from the base outwards: `segments[0]` is segment 1. Never empty.
    pub segments: Vec<Segment>,
    /// Sensor mounts in file order, ids unique and each ≤ `segments.len()`. May be empty.
    pub sensors: Vec<SensorMount>,
    /// The base's actuated joints (`[base]`, seed 001's insertion d and roll φ); `None`: the
    /// base is fixed, as Bajo & Simaan's is.
    pub base: Option<BaseSpec>,
    /// What the sensor guard needs to know of the robot's shape (`[guard]`).
    pub guard: GuardSpec,
}

/// What the sensor guard needs to know of the robot's shape (`[guard]`; docs/methods.md,
/// "Sensor faults").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardSpec {
    /// How far the sensor two segments share may stand off both segments' arcs, equally and
    /// oppositely, before the guard says it moved on its disk (the creep check), m: above what
    /// the robot's own shape does in free motion and under contacts.
    pub creep_bound_m: f64,
}

/// The creep check's bound unless the robot file gives one, m: Bajo & Simaan's robot on its
/// elastic backbones stays within 0.59 mm in the calibration runs (docs/methods.md).
pub const DEFAULT_CREEP_BOUND_M: f64 = 1e-3;

impl Default for GuardSpec {
    fn default() -> Self {
        Self {
            creep_bound_m: DEFAULT_CREEP_BOUND_M,
        }
    }
}

/// Which base joints a robot has (`[base]`): seed 001's linear and rotation motion units, which
/// feed the whole arm along the world's z axis and roll it about that axis (Section III-C).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseSpec {
    /// The insertion's range [d_min, d_max], m (0 ≤ d_min < d_max; the seed's [0, L0]);
    /// `None`: no insertion.
    pub insertion_range_m: Option<(f64, f64)>,
    /// The base rolls (without bound: the rotation unit turns freely).
    pub roll: bool,
}

impl BaseSpec {
    /// Whether the base joints `b` are within what this base can do (insertion in range, roll
    /// only with a rotation unit; a joint the base lacks must be zero).
    pub fn admits(&self, b: &crate::sample::BaseJoints) -> bool {
        let insertion_ok = match self.insertion_range_m {
            Some((lo, hi)) => (lo..=hi).contains(&b.insertion_m),
            None => b.insertion_m == 0.0,
        };
        insertion_ok && (self.roll || b.roll_rad == 0.0) && b.roll_rad.is_finite()
    }
}

/// One continuum segment: N rigid disks spread evenly along a backbone of length L.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Backbone length L_k from the segment's base to its end disk, m (> 0).
    pub length_m: f64,
    /// Number of disks N_k (≥ 1), the end disk included and the base excluded: disk j sits at
    /// σ = j·L/N, j = N is the end disk.
    pub disks: usize,
    /// Axial thickness of one disk, m; smaller than the disk pitch L/N so disks do not overlap.
    pub disk_height_m: f64,
    /// Outer radius of the disks, m (the collision radius).
    pub disk_radius_m: f64,
    /// Bending stiffness EI of the segment's backbone bundle (everything elastic that bends with
    /// the segment), N·m². The simulator springs each gap with k ≈ EI/ℓ_gap.
    pub bending_stiffness_n_m2: f64,
    /// Largest bending angle one gap between consecutive disks can take, rad, in (0, π/2]
    /// (DESectBot's disks touch at 16°); `None` means the geometry does not limit it.
    pub gap_limit_rad: Option<f64>,
    /// How consecutive disks are joined (the file's `skeleton`, `"ball"` where it gives none).
    pub skeleton: Skeleton,
    /// How the segment is bent: its backbones or tendons.
    pub actuation: Actuation,
    /// The thresholds Algorithm 1 uses on this segment.
    pub detection: Detection,
}

/// How consecutive disks of a segment are joined: what the simulator builds between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Skeleton {
    /// An elastic backbone bundle that bends about any axis in the disk plane and twists
    /// stiffly (Bajo & Simaan's primary backbone): a ball joint mid-gap.
    #[default]
    Ball,
    /// DESectBot's spatial cross-curved disks (seed 001, Section II-B): each gap rolls about
    /// one axis in the disk plane, successive gaps turned 90°, no twist. Gap j (1-based) turns
    /// about Rz(phase)·x̂ for odd j and Rz(phase)·ŷ for even j, phase being the segment's
    /// actuation phase (the holes and the arcs are cut in the same disk). Needs an even number
    /// of disks: gaps come in crossed pairs, and only so does the segment bend alike in every
    /// direction.
    Scd,
}

/// What pulls (and maybe pushes) a segment into shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActuatorKind {
    /// Superelastic secondary backbones, as in Bajo & Simaan's robot; can push and pull.
    Backbone,
    /// Tendons (cables), as in DESectBot; can only pull.
    Tendon,
}

/// Where a segment's actuators run on their way from the actuation unit to the segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Routing {
    /// The actuators run only through their own segment: proximal primary backbones are tubes
    /// that carry them through, so bending a proximal segment does not change their lengths
    /// (decoupled actuation, G = I).
    Central,
    /// The actuators also pass through every proximal segment, in holes at radius
    /// `pitch_radius_m` at the same angles, so bending a proximal segment changes their lengths
    /// (physical coupling; DESectBot's eq (14) compensates for it).
    Offset,
}

/// Which way an actuator can apply force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Drive {
    /// Pushes and pulls (backbones).
    PushPull,
    /// Pulls only; goes slack instead of pushing (tendons).
    PullOnly,
}

/// A segment's actuators, evenly spaced on a circle in the disk frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuation {
    /// Backbones or tendons.
    pub kind: ActuatorKind,
    /// Number of actuators m (≥ 3, so that eq (13)'s cosines cos(δ + β_i) span the bending
    /// plane and every bending direction can be commanded).
    pub count: usize,
    /// Radius r of the circle of actuator holes, m, 0 < r < disk radius (and for `Offset`
    /// routing, below every proximal disk radius too).
    pub pitch_radius_m: f64,
    /// Angle of actuator 0 in the disk frame, rad, measured from x about z. Actuator i sits at
    /// `phase_rad + i·2π/count` (see [`Actuation::angle_rad`]).
    pub phase_rad: f64,
    /// Where the actuators run.
    pub routing: Routing,
    /// Push-pull or pull-only.
    pub drive: Drive,
    /// Coulomb coefficient μ of the lines sliding through the disks' holes (and through the
    /// proximal segments' central tube), in [0, 1]; 0 where the file gives none. The
    /// simulator uses it only where a scene switches line friction on (`[physics]
    /// line_friction = "robot"`, docs/physics.md "Line friction").
    pub line_friction: f64,
    /// Viscous coefficient of that sliding, per disk the line slides through, N·s/m (≥ 0; 0
    /// where the file gives none).
    pub line_viscous_n_s_m: f64,
    /// Largest tension the drive of each line applies, N (> 0): its servo saturates there (a
    /// push-pull drive also at −max). Where the file gives none, a pull-only line takes
    /// [`DEFAULT_TENDON_MAX_TENSION_N`] and a push-pull one is unlimited (∞).
    pub max_tension_n: f64,
}

/// The largest tension of a pull-only line whose robot file gives none, N: where seed 001's
/// 0.5 mm NiTi tendons reach the low end (400 MPa) of a superelastic wire's loading plateau,
/// 400 MPa · π(0.25 mm)² = 78.5 N. Pulled harder, such a tendon transforms and stretches by
/// several percent at about that force, so no drive holds its length beyond it; the seed's
/// motors (Maxon ECX SPEED 16 L with a GPX 16 HP 44:1 gearhead) drive cable sliders through a
/// transmission it does not give, so their limit in newtons is unknown (docs/decisions.md).
pub const DEFAULT_TENDON_MAX_TENSION_N: f64 = 400e6 * std::f64::consts::PI * 0.25e-3 * 0.25e-3;

/// Per-segment thresholds of Algorithm 1 (Bajo & Simaan 2012).
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Screw-motion-deviation threshold ε, m (> 0): a mean SMD above it over the window flags
    /// a contact.
    pub epsilon_m: f64,
    /// Angular-velocity gate ζ, rad/s (≥ 0): the SMD is only trusted while the model's ‖ω‖
    /// exceeds it, because the screw axis is ill-defined near rest.
    pub zeta_rad_s: f64,
    /// Length Q of the detection window, s (> 0).
    pub window_s: f64,
}

/// Where an electromagnetic tracker sits and how fast it reports.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorMount {
    /// 0 = on the robot's base, k = on the end disk of segment k.
    pub id: usize,
    /// Pose of the sensor in the frame of the disk it is fixed to (translation in m); identity
    /// when the file gives none.
    pub offset: Iso3,
    /// Sample rate, Hz (> 0); `None` leaves it to the scenario or the tracker model.
    pub rate_hz: Option<f64>,
}

impl Robot {
    /// Reads and validates the robot file at `path` (TOML, units in the key names, see
    /// `scenes/robots/bajo2012.toml`).
    ///
    /// # Errors
    /// [`RobotError::Io`] if the file cannot be read, [`RobotError::Parse`] for TOML syntax,
    /// type, unknown-key and missing-key errors, [`RobotError::Invalid`] for values that break a
    /// rule; the last two point at a line and column. Never panics.
    pub fn load(path: &Path) -> Result<Robot, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Robot::from_toml_str(&text, path)
    }

    /// Parses and validates a robot description from `text`; `path` is used only in error
    /// messages (pass the file the text came from, or a made-up name).
    ///
    /// # Errors
    /// As [`Robot::load`], without `Io`.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Robot, RobotError> {
        let raw = super::schema::parse(text, path)?;
        super::validate::build(raw, text, path)
    }

    /// Number of segments n (≥ 1).
    pub fn n_segments(&self) -> usize {
        self.segments.len()
    }

    /// The sample rate the robot's sensor mounts ask for, Hz (validation makes them agree), or
    /// `None` where no mount names one and the tracker's own rate applies.
    pub fn sensor_rate_hz(&self) -> Option<f64> {
        self.sensors.iter().find_map(|s| s.rate_hz)
    }

    /// The sensor with this id (0 = base, k = end disk of segment k), if the robot has one.
    pub fn sensor(&self, id: usize) -> Option<&SensorMount> {
        self.sensors.iter().find(|s| s.id == id)
    }

    /// Segment k, 1-based as in the paper (`segment(1)` is the proximal one); `None` for 0 or
    /// k > n.
    pub fn segment(&self, k: usize) -> Option<&Segment> {
        k.checked_sub(1).and_then(|i| self.segments.get(i))
    }

    /// The same robot with every segment's bending stiffness multiplied by `factor`: a method's
    /// model that is off (robustness studies; the simulator keeps the file's).
    pub fn with_stiffness_scaled(&self, factor: f64) -> Robot {
        let mut robot = self.clone();
        for seg in &mut robot.segments {
            seg.bending_stiffness_n_m2 *= factor;
        }
        robot
    }

    /// Total backbone length Σ L_k, m.
    pub fn total_length_m(&self) -> f64 {
        self.segments.iter().map(|s| s.length_m).sum()
    }
}

impl Segment {
    /// Disk pitch L/N, m: the arc length from one disk to the next (and from the base to disk 1).
    pub fn disk_pitch_m(&self) -> f64 {
        self.length_m / self.disks as f64
    }

    /// Arc length σ = j·L/N of disk j, m; j = 0 is the segment's base, j = N the end disk.
    /// Meant for j = 0..=N; a larger j extrapolates past the end disk (no panic).
    pub fn sigma_of_disk_m(&self, j: usize) -> f64 {
        j as f64 * self.disk_pitch_m()
    }

    /// Clear axial gap between consecutive disks of the straight segment, L/N − disk height, m
    /// (> 0).
    pub fn gap_m(&self) -> f64 {
        self.disk_pitch_m() - self.disk_height_m
    }

    /// Unit rotation axis of gap j (1-based: the gap below disk j) of an SCD segment, in the
    /// disk frame: Rz(phase)·x̂ for odd j, Rz(phase)·ŷ for even j (see [`Skeleton::Scd`]).
    pub fn scd_gap_axis(&self, j: usize) -> crate::math::Vec3 {
        let (s, c) = self.actuation.phase_rad.sin_cos();
        if j % 2 == 1 {
            crate::math::Vec3::new(c, s, 0.0)
        } else {
            crate::math::Vec3::new(-s, c, 0.0)
        }
    }
}

impl Actuation {
    /// Angle φ_i of actuator i in the disk frame, `phase_rad + i·2π/count`, rad.
    pub fn angle_rad(&self, i: usize) -> f64 {
        Self::spaced_angle_rad(self.phase_rad, self.count, i)
    }

    /// φ_i = phase + i·2π/m of eq (13): the angle of actuator i of `count` = m evenly spaced
    /// from `phase_rad`, rad. The one definition of where an actuator sits, for the robot's
    /// holes (the simulator) and for eqs (13)–(16) (the kinematics); it lives with the
    /// robot's data so that the data layer needs nothing above it.
    ///
    /// # Examples
    /// ```
    /// use axode::robot::Actuation;
    /// let third = std::f64::consts::TAU / 3.0;
    /// assert!((Actuation::spaced_angle_rad(0.25, 3, 2) - (0.25 + 2.0 * third)).abs() < 1e-15);
    /// ```
    pub fn spaced_angle_rad(phase_rad: f64, count: usize, i: usize) -> f64 {
        phase_rad + i as f64 * std::f64::consts::TAU / count as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(length_m: f64, disks: usize) -> Segment {
        Segment {
            length_m,
            disks,
            disk_height_m: 0.001,
            disk_radius_m: 0.004,
            bending_stiffness_n_m2: 6e-4,
            gap_limit_rad: None,
            skeleton: Skeleton::Ball,
            actuation: Actuation {
                kind: ActuatorKind::Backbone,
                count: 3,
                pitch_radius_m: 0.003,
                phase_rad: 0.25,
                routing: Routing::Central,
                drive: Drive::PushPull,
                line_friction: 0.0,
                line_viscous_n_s_m: 0.0,
                max_tension_n: f64::INFINITY,
            },
            detection: Detection {
                epsilon_m: 0.01,
                zeta_rad_s: 0.1,
                window_s: 0.5,
            },
        }
    }

    #[test]
    fn disk_arc_lengths_are_j_l_over_n_with_the_end_disk_at_l() {
        let s = segment(0.045, 6);
        assert!((s.disk_pitch_m() - 0.0075).abs() < 1e-15);
        assert_eq!(s.sigma_of_disk_m(0), 0.0);
        assert!((s.sigma_of_disk_m(4) - 0.030).abs() < 1e-15);
        assert!((s.sigma_of_disk_m(6) - 0.045).abs() < 1e-15);
        assert!((s.gap_m() - 0.0065).abs() < 1e-15);
    }

    #[test]
    fn actuators_are_evenly_spaced_from_the_phase() {
        let a = segment(0.05, 7).actuation;
        let step = std::f64::consts::TAU / 3.0;
        for i in 0..3 {
            assert!((a.angle_rad(i) - (0.25 + i as f64 * step)).abs() < 1e-15);
        }
        // Actuator `count` comes back to actuator 0, one turn on.
        assert!((a.angle_rad(3) - a.angle_rad(0) - std::f64::consts::TAU).abs() < 1e-14);
    }

    #[test]
    fn segments_and_sensors_are_found_by_paper_numbers() {
        let r = Robot {
            name: "r".into(),
            description: String::new(),
            segments: vec![segment(0.05, 7), segment(0.045, 6)],
            sensors: vec![SensorMount {
                id: 2,
                offset: Iso3::identity(),
                rate_hz: Some(25.0),
            }],
            base: None,
            guard: GuardSpec::default(),
        };
        assert_eq!(r.n_segments(), 2);
        assert!(r.segment(0).is_none());
        assert_eq!(r.segment(2).unwrap().disks, 6);
        assert!(r.segment(3).is_none());
        assert_eq!(r.sensor(2).unwrap().rate_hz, Some(25.0));
        assert!(r.sensor(0).is_none());
        assert!((r.total_length_m() - 0.095).abs() < 1e-15);
    }
}
