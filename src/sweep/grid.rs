//! The `[grid]` of a sweep spec: scene variations whose cartesian product is run, and how one
//! grid point changes a scenario (also what `axode run --set KEY=VALUE` applies).

use crate::control::{ControllerConfig, TieredGains};
use crate::scenario::{ObstacleSpec, Scenario, SensorSpec, Trajectory};
use crate::sensors::{FaultKind, FaultSpec, TrackerPreset};
use crate::sim::{Compliance, LineFriction};

use super::SweepError;

/// A scene variation a grid can sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GridKey {
    /// `hit_segment`: the segment of the scene's first `hit` obstacle.
    HitSegment,
    /// `hit_disk`: its disk.
    HitDisk,
    /// `hit_at_s`: its instant, s.
    HitAtS,
    /// `speed`: the trajectory's speed scale (2 = twice as fast).
    Speed,
    /// `preset`: the tracker preset.
    Preset,
    /// `jitter_mm`: the tracker's white position noise, mm.
    JitterMm,
    /// `jitter_deg`: its white rotation noise, degrees.
    JitterDeg,
    /// `friction`: every obstacle's Coulomb friction coefficient.
    Friction,
    /// `compliance`: every obstacle's contact compliance (`"rigid"` or a table).
    Compliance,
    /// `load_cells`: the load-cell preset on the actuation lines (or `"none"`).
    LoadCells,
    /// `line_friction`: the actuation lines' friction, as the scene's `[physics]
    /// line_friction` (`"off"`, `"robot"` or a Coulomb coefficient in [0, 1]).
    LineFriction,
    /// `controller`: `"open-loop"` or `"tiered"` (the scene's own gains if it names the tiered
    /// controller, else the defaults).
    Controller,
    /// `tip_payload_g`: a payload on the robot's last disk, g (the scene's `[physics]
    /// tip_payload_g`).
    TipPayloadG,
    /// `fault`: a tracker fault of one class with everything else drawn, or several at once
    /// joined by `+` (`"none"` keeps the scene's own faults; any other replaces them).
    Fault,
    /// `fault_mm`: the position size of the point's sized faults (a jump's step, a metal
    /// object's peak distortion, a creep's slide), mm; applied after `fault`, and nothing to a point without one.
    FaultMm,
    /// `fault_deg`: their rotation size, degrees.
    FaultDeg,
}

/// One value of a grid axis.
#[derive(Debug, Clone, PartialEq)]
pub enum GridValue {
    Int(u64),
    Float(f64),
    Text(String),
    Compliance(Option<Compliance>),
}

/// One axis of the grid: a key and its values, in the order written.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    pub key: GridKey,
    pub values: Vec<GridValue>,
}

/// One point of the grid as applied to one scene: the keys that apply to it, each with a value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridPoint(pub Vec<(GridKey, GridValue)>);

impl GridKey {
    /// Every key, in the order columns are written.
    pub const ALL: [GridKey; 16] = [
        GridKey::HitSegment,
        GridKey::HitDisk,
        GridKey::HitAtS,
        GridKey::Speed,
        GridKey::Preset,
        GridKey::JitterMm,
        GridKey::JitterDeg,
        GridKey::Friction,
        GridKey::Compliance,
        GridKey::LoadCells,
        GridKey::LineFriction,
        GridKey::Controller,
        GridKey::TipPayloadG,
        GridKey::Fault,
        GridKey::FaultMm,
        GridKey::FaultDeg,
    ];

    /// The key as a spec writes it (`hit_disk`).
    pub fn name(self) -> &'static str {
        match self {
            GridKey::HitSegment => "hit_segment",
            GridKey::HitDisk => "hit_disk",
            GridKey::HitAtS => "hit_at_s",
            GridKey::Speed => "speed",
            GridKey::Preset => "preset",
            GridKey::JitterMm => "jitter_mm",
            GridKey::JitterDeg => "jitter_deg",
            GridKey::Friction => "friction",
            GridKey::Compliance => "compliance",
            GridKey::LoadCells => "load_cells",
            GridKey::LineFriction => "line_friction",
            GridKey::Controller => "controller",
            GridKey::TipPayloadG => "tip_payload_g",
            GridKey::Fault => "fault",
            GridKey::FaultMm => "fault_mm",
            GridKey::FaultDeg => "fault_deg",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the key changes anything in `scenario` (the hit keys need a `hit` obstacle,
    /// friction and compliance an obstacle; every robot has actuation lines).
    pub fn applies_to(self, scenario: &Scenario) -> bool {
        match self {
            GridKey::HitSegment | GridKey::HitDisk | GridKey::HitAtS => scenario
                .obstacles
                .iter()
                .any(|o| matches!(o, ObstacleSpec::Hit { .. })),
            GridKey::Speed => moves(&scenario.trajectory),
            GridKey::Preset
            | GridKey::JitterMm
            | GridKey::JitterDeg
            | GridKey::LoadCells
            | GridKey::LineFriction
            | GridKey::TipPayloadG
            | GridKey::Fault
            | GridKey::FaultMm
            | GridKey::FaultDeg => true,
            // A task-space trajectory has its own controller (damped least squares).
            GridKey::Controller => !matches!(scenario.trajectory, Trajectory::TaskSpace(_)),
            GridKey::Friction | GridKey::Compliance => !scenario.obstacles.is_empty(),
        }
    }

    /// What values the key takes.
    pub(super) fn kind(self) -> ValueKind {
        match self {
            GridKey::HitSegment | GridKey::HitDisk => ValueKind::PositiveInt,
            GridKey::Speed => ValueKind::Positive,
            GridKey::HitAtS
            | GridKey::JitterMm
            | GridKey::JitterDeg
            | GridKey::Friction
            | GridKey::TipPayloadG
            | GridKey::FaultMm
            | GridKey::FaultDeg => ValueKind::NonNegative,
            GridKey::Preset => ValueKind::Preset,
            GridKey::Compliance => ValueKind::Compliance,
            GridKey::LoadCells => ValueKind::LoadCells,
            GridKey::LineFriction => ValueKind::LineFriction,
            GridKey::Controller => ValueKind::Controller,
            GridKey::Fault => ValueKind::Fault,
        }
    }

    /// The names of every key, for messages (`hit_segment, hit_disk, …`).
    pub(super) fn all_names() -> String {
        Self::ALL.map(GridKey::name).join(", ")
    }
}

/// The values a grid key takes, and the checks they pass (shared by the spec and `--set`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ValueKind {
    /// An integer ≥ 1 ([`GridValue::Int`]).
    PositiveInt,
    /// A finite number ≥ 0 ([`GridValue::Float`]).
    NonNegative,
    /// A finite number > 0 ([`GridValue::Float`]).
    Positive,
    /// A tracker preset's name ([`GridValue::Text`], canonical spelling).
    Preset,
    /// `rigid` or a spring-damper ([`GridValue::Compliance`]).
    Compliance,
    /// A load-cell preset's name or `none` ([`GridValue::Text`], canonical spelling).
    LoadCells,
    /// `off`, `robot` ([`GridValue::Text`]) or a Coulomb coefficient in [0, 1]
    /// ([`GridValue::Float`]).
    LineFriction,
    /// A controller's kind, `open-loop` or `tiered` ([`GridValue::Text`]).
    Controller,
    /// A tracker fault's class or `none` ([`GridValue::Text`]).
    Fault,
}

impl ValueKind {
    /// What the key expects, for messages.
    pub(super) fn expected(self) -> &'static str {
        match self {
            ValueKind::PositiveInt => "a positive integer",
            ValueKind::NonNegative => "a number ≥ 0",
            ValueKind::Positive => "a number > 0",
            ValueKind::Preset => "a tracker preset name",
            ValueKind::LoadCells => "a load-cell preset name or \"none\"",
            ValueKind::Compliance => {
                "\"rigid\" or a table { stiffness_n_m = .., damping_n_s_m = .. }"
            }
            ValueKind::LineFriction => "\"off\", \"robot\" or a Coulomb coefficient in [0, 1]",
            ValueKind::Controller => "\"open-loop\" or \"tiered\"",
            ValueKind::Fault => "\"none\" or a fault class (dropout-burst, metal, jump, nan, out-of-range, non-unit, frozen, creep), or several joined by +",
        }
    }
}

/// An integer value of a [`ValueKind::PositiveInt`] key.
pub(super) fn check_positive_int(x: i64) -> Result<u64, String> {
    match u64::try_from(x) {
        Ok(u) if u >= 1 => Ok(u),
        _ => Err(format!("must be a positive integer, got {x}")),
    }
}

/// A number of a [`ValueKind::NonNegative`] or [`ValueKind::Positive`] key.
pub(super) fn check_number(kind: ValueKind, x: f64) -> Result<f64, String> {
    match kind {
        ValueKind::Positive if !(x.is_finite() && x > 0.0) => {
            Err(format!("must be a positive number, got {x}"))
        }
        ValueKind::NonNegative if !(x.is_finite() && x >= 0.0) => {
            Err(format!("must be zero or a positive number, got {x}"))
        }
        // −0 is written as 0.
        _ => Ok(if x == 0.0 { 0.0 } else { x }),
    }
}

/// The names a [`ValueKind::LineFriction`] key takes besides a number.
pub(super) const LINE_FRICTION_NAMES: [&str; 2] = ["off", "robot"];

/// A [`ValueKind::LineFriction`] value: one of [`LINE_FRICTION_NAMES`] ([`GridValue::Text`]),
/// or a number in [0, 1] ([`GridValue::Float`]).
pub(super) fn check_line_friction_name(name: &str) -> Result<GridValue, String> {
    if LINE_FRICTION_NAMES.contains(&name) {
        Ok(GridValue::Text(name.to_owned()))
    } else {
        Err(format!(
            "must be {}, got {name:?}",
            ValueKind::LineFriction.expected()
        ))
    }
}

/// A Coulomb coefficient of a [`ValueKind::LineFriction`] key.
pub(super) fn check_line_friction(x: f64) -> Result<GridValue, String> {
    if (0.0..=1.0).contains(&x) {
        // −0 is written as 0.
        Ok(GridValue::Float(if x == 0.0 { 0.0 } else { x }))
    } else {
        Err(format!(
            "must be {}, got {x}",
            ValueKind::LineFriction.expected()
        ))
    }
}

/// A tracker preset's canonical name (ASCII case and surrounding blanks ignored).
pub(super) fn check_preset(name: &str) -> Result<String, String> {
    TrackerPreset::named(name)
        .map(|(canonical, _)| canonical.to_owned())
        .ok_or_else(|| {
            format!(
                "unknown tracker preset {name:?}: expected one of {}",
                TrackerPreset::names().join(", ")
            )
        })
}

/// A load-cell preset's canonical name, or `none`.
pub(super) fn check_load_cells(name: &str) -> Result<String, String> {
    crate::scenario::load_cells(name.trim())
        .map(|p| p.map_or_else(|| "none".to_owned(), |p| p.name))
}

/// A controller's kind as [`ControllerConfig::kind_name`] writes it (surrounding blanks
/// ignored).
pub(super) fn check_controller(name: &str) -> Result<String, String> {
    let name = name.trim();
    CONTROLLER_KINDS
        .iter()
        .find(|k| **k == name)
        .map(|k| (*k).to_owned())
        .ok_or_else(|| {
            format!(
                "unknown controller {name:?}: expected one of {}",
                CONTROLLER_KINDS.join(", ")
            )
        })
}

/// A fault class's name, or `none` (surrounding blanks ignored).
pub(super) fn check_fault(name: &str) -> Result<String, String> {
    fault_kinds(name)?;
    Ok(name.trim().to_owned())
}

/// Most faults one grid value may put on a trial.
const MAX_FAULTS_PER_VALUE: usize = 4;

/// The classes a `fault` value names: none for `"none"`, otherwise one or several joined by
/// `+` (`"jump+dropout-burst"`: both on the same trial, each drawn).
pub(super) fn fault_kinds(name: &str) -> Result<Vec<FaultKind>, String> {
    let name = name.trim();
    if name == "none" {
        return Ok(Vec::new());
    }
    let kinds = name
        .split('+')
        .map(|part| {
            FaultKind::parse(part.trim()).ok_or_else(|| {
                format!(
                    "unknown fault {:?}: expected \"none\" or one of {}, or several joined by \
                     + (\"jump+dropout-burst\")",
                    part.trim(),
                    FaultKind::ALL.map(FaultKind::name).join(", ")
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if kinds.len() > MAX_FAULTS_PER_VALUE {
        return Err(format!(
            "{} faults in one value: at most {MAX_FAULTS_PER_VALUE}",
            kinds.len()
        ));
    }
    Ok(kinds)
}

/// The controllers a grid can choose.
const CONTROLLER_KINDS: [&str; 2] = ["open-loop", "tiered"];

/// A spring-damper: stiffness > 0 N/m, damping ≥ 0 N·s/m.
pub(super) fn check_compliance(
    stiffness_n_m: f64,
    damping_n_s_m: f64,
) -> Result<Compliance, String> {
    if !(stiffness_n_m.is_finite() && stiffness_n_m > 0.0) {
        return Err(format!(
            "the stiffness must be a positive number (N/m), got {stiffness_n_m}"
        ));
    }
    if !(damping_n_s_m.is_finite() && damping_n_s_m >= 0.0) {
        return Err(format!(
            "the damping must be zero or a positive number (N·s/m), got {damping_n_s_m}"
        ));
    }
    Ok(Compliance {
        stiffness_n_m,
        damping_n_s_m,
    })
}

/// Whether the trajectory commands any motion.
fn moves(trajectory: &Trajectory) -> bool {
    match trajectory {
        Trajectory::Quintic(q) => q.psi_start != q.psi_end,
        Trajectory::Waypoints { points } => points.windows(2).any(|w| w[0].1 != w[1].1),
        Trajectory::TaskSpace(path) => path.points.windows(2).any(|w| w[0].1 != w[1].1),
    }
}

impl GridValue {
    /// The value as a CSV cell and in labels (shortest round-trip decimal for floats).
    pub fn to_cell(&self) -> String {
        match self {
            GridValue::Int(i) => i.to_string(),
            GridValue::Float(x) => x.to_string(),
            GridValue::Text(s) => s.clone(),
            GridValue::Compliance(None) => RIGID.to_owned(),
            GridValue::Compliance(Some(c)) => {
                format!("k={};c={}", c.stiffness_n_m, c.damping_n_s_m)
            }
        }
    }

    /// The value of `key` written as [`GridValue::to_cell`] writes it (`--set` values).
    fn parse_cell(key: GridKey, text: &str) -> Result<GridValue, String> {
        let text = text.trim();
        match key.kind() {
            ValueKind::PositiveInt => {
                let x: i64 = text
                    .parse()
                    .map_err(|_| format!("must be a positive integer, got {text:?}"))?;
                check_positive_int(x).map(GridValue::Int)
            }
            kind @ (ValueKind::NonNegative | ValueKind::Positive) => {
                let x: f64 = text
                    .parse()
                    .map_err(|_| format!("must be {}, got {text:?}", kind.expected()))?;
                check_number(kind, x).map(GridValue::Float)
            }
            ValueKind::Preset => check_preset(text).map(GridValue::Text),
            ValueKind::LoadCells => check_load_cells(text).map(GridValue::Text),
            ValueKind::Compliance => parse_compliance_cell(text).map(GridValue::Compliance),
            ValueKind::LineFriction => match text.parse::<f64>() {
                Ok(x) => check_line_friction(x),
                Err(_) => check_line_friction_name(text),
            },
            ValueKind::Controller => check_controller(text).map(GridValue::Text),
            ValueKind::Fault => check_fault(text).map(GridValue::Text),
        }
    }
}

/// The cell of a rigid contact.
const RIGID: &str = "rigid";

/// `rigid`, or `k=<N/m>;c=<N·s/m>` (`c` may be left out: no damping).
fn parse_compliance_cell(text: &str) -> Result<Option<Compliance>, String> {
    if text == RIGID {
        return Ok(None);
    }
    let form = || format!("must be \"rigid\" or \"k=<N/m>;c=<N·s/m>\" (k=50;c=0.5), got {text:?}");
    let (mut k, mut c) = (None, None);
    for part in text.split(';') {
        let (name, value) = part.split_once('=').ok_or_else(form)?;
        let slot = match name.trim() {
            "k" => &mut k,
            "c" => &mut c,
            _ => return Err(form()),
        };
        if slot.is_some() {
            return Err(form());
        }
        *slot = Some(value.trim().parse::<f64>().map_err(|_| form())?);
    }
    let k = k.ok_or_else(form)?;
    check_compliance(k, c.unwrap_or(0.0)).map(Some)
}

/// The grid points of `grid` for `scenario`: the cartesian product of the axes that apply to it
/// (first axis slowest), one empty point when none applies.
pub fn points_for(grid: &[GridAxis], scenario: &Scenario) -> Vec<GridPoint> {
    let axes: Vec<&GridAxis> = grid.iter().filter(|a| a.key.applies_to(scenario)).collect();
    let mut points = vec![GridPoint::default()];
    for axis in axes {
        points = points
            .iter()
            .flat_map(|p| {
                axis.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.0.push((axis.key, v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

impl GridPoint {
    /// `scenario` changed as the point says.
    ///
    /// # Errors
    /// [`SweepError::Grid`] for a value the scene cannot take.
    pub fn apply(&self, scenario: &Scenario) -> Result<Scenario, SweepError> {
        let mut s = scenario.clone();
        let mut pairs: Vec<&(GridKey, GridValue)> = self.0.iter().collect();
        pairs.sort_by_key(|(k, _)| *k);
        let mut hit_changed = false;
        for (key, value) in pairs {
            let key = *key;
            let err = |message: String| SweepError::Grid {
                scene: scenario.name.clone(),
                key: key.name().to_owned(),
                value: value.to_cell(),
                message,
            };
            let is_hit = matches!(
                key,
                GridKey::HitSegment | GridKey::HitDisk | GridKey::HitAtS
            );
            if hit_changed && !is_hit {
                // The hit as the hit keys left it, against the scene's own duration (a speed
                // moves the hit with the motion).
                check_hit(&s, self).map_err(|(k, m)| grid_err(scenario, self, k, m))?;
                hit_changed = false;
            }
            match key {
                GridKey::HitSegment | GridKey::HitDisk | GridKey::HitAtS => {
                    let hit = s.obstacles.iter_mut().find_map(|o| match o {
                        ObstacleSpec::Hit {
                            segment,
                            disk,
                            at_s,
                            ..
                        } => Some((segment, disk, at_s)),
                        ObstacleSpec::Explicit(_) => None,
                    });
                    let Some((segment, disk, at_s)) = hit else {
                        return Err(err("the scene has no hit obstacle".into()));
                    };
                    match key {
                        GridKey::HitSegment => *segment = int(key, value).map_err(err)?,
                        GridKey::HitDisk => *disk = int(key, value).map_err(err)?,
                        _ => *at_s = float(key, value).map_err(err)?,
                    }
                    hit_changed = true;
                }
                GridKey::Speed => speed_up(&mut s, float(key, value).map_err(err)?).map_err(err)?,
                GridKey::Preset => {
                    let GridValue::Text(name) = value else {
                        return Err(err(format!("must be {}", key.kind().expected())));
                    };
                    let name = check_preset(name).map_err(err)?;
                    let sensors = &s.sensors;
                    let faults = sensors.faults.clone();
                    s.sensors = SensorSpec::resolve(
                        &name,
                        sensors.overrides,
                        sensors.add_mounts.clone(),
                        &s.robot,
                    )
                    .ok_or_else(|| err(format!("unknown tracker preset {name:?}")))?;
                    s.sensors.faults = faults;
                }
                GridKey::LoadCells => {
                    let GridValue::Text(name) = value else {
                        return Err(err(format!("must be {}", key.kind().expected())));
                    };
                    s.sensors.load_cells = crate::scenario::load_cells(name).map_err(err)?;
                }
                GridKey::JitterMm => {
                    let m = float(key, value).map_err(err)? * 1e-3;
                    s.sensors.overrides.jitter_position_m = Some(m);
                    s.sensors.tracker.jitter_position_m = m;
                }
                GridKey::JitterDeg => {
                    let rad = float(key, value).map_err(err)?.to_radians();
                    s.sensors.overrides.jitter_rotation_rad = Some(rad);
                    s.sensors.tracker.jitter_rotation_rad = rad;
                }
                GridKey::Friction => {
                    let mu = float(key, value).map_err(err)?;
                    for o in &mut s.obstacles {
                        match o {
                            ObstacleSpec::Explicit(o) => o.friction = mu,
                            ObstacleSpec::Hit { friction, .. } => *friction = mu,
                        }
                    }
                }
                GridKey::LineFriction => {
                    s.physics.line_friction = Some(match value {
                        GridValue::Text(name) if name == "robot" => LineFriction::Robot,
                        GridValue::Text(name) if name == "off" => LineFriction::Off,
                        GridValue::Text(name) => return Err(err(format!("unknown name {name:?}"))),
                        _ => {
                            let mu = float(key, value).map_err(err)?;
                            check_line_friction(mu).map_err(err)?;
                            LineFriction::Coulomb(mu)
                        }
                    });
                }
                GridKey::TipPayloadG => {
                    s.physics.tip_payload_kg = Some(float(key, value).map_err(err)? * 1e-3);
                }
                GridKey::Fault => {
                    let GridValue::Text(name) = value else {
                        return Err(err(format!("must be {}", key.kind().expected())));
                    };
                    let kinds = fault_kinds(name).map_err(err)?;
                    if !kinds.is_empty() {
                        s.sensors.faults = kinds.into_iter().map(FaultSpec::drawn).collect();
                    }
                }
                GridKey::FaultMm | GridKey::FaultDeg => {
                    let size = float(key, value).map_err(err)?;
                    let sized = s.sensors.faults.iter_mut().filter(|f| f.kind.is_sized());
                    for f in sized {
                        if key == GridKey::FaultMm {
                            f.magnitude_mm = Some(size);
                        } else {
                            f.magnitude_deg = Some(size);
                        }
                    }
                }
                GridKey::Controller => {
                    let GridValue::Text(name) = value else {
                        return Err(err(format!("must be {}", key.kind().expected())));
                    };
                    if matches!(s.trajectory, Trajectory::TaskSpace(_)) {
                        return Err(err(
                            "does not apply to a task-space trajectory: its controller is \
                             damped least squares on the tip sensor"
                                .into(),
                        ));
                    }
                    s.controller = match check_controller(name).map_err(err)?.as_str() {
                        "tiered" => match scenario.controller {
                            own @ ControllerConfig::Tiered(_) => own,
                            ControllerConfig::OpenLoop => {
                                ControllerConfig::Tiered(TieredGains::default())
                            }
                        },
                        _ => ControllerConfig::OpenLoop,
                    };
                }
                GridKey::Compliance => {
                    let GridValue::Compliance(c) = value else {
                        return Err(err(format!("must be {}", key.kind().expected())));
                    };
                    if let Some(c) = c {
                        check_compliance(c.stiffness_n_m, c.damping_n_s_m).map_err(err)?;
                    }
                    for o in &mut s.obstacles {
                        match o {
                            ObstacleSpec::Explicit(o) => o.compliance = *c,
                            ObstacleSpec::Hit { compliance, .. } => *compliance = *c,
                        }
                    }
                }
            }
        }
        if hit_changed {
            check_hit(&s, self).map_err(|(k, m)| grid_err(scenario, self, k, m))?;
        }
        Ok(s)
    }

    /// A point from `KEY=VALUE` assignments (`axode run --set hit_disk=3`).
    pub fn parse_assignments(items: &[String]) -> Result<GridPoint, String> {
        let mut pairs: Vec<(GridKey, GridValue)> = Vec::with_capacity(items.len());
        for item in items {
            let Some((name, text)) = item.split_once('=') else {
                return Err(format!(
                    "{item:?}: expected KEY=VALUE with KEY one of {}",
                    GridKey::all_names()
                ));
            };
            let name = name.trim();
            let key = GridKey::parse(name).ok_or_else(|| {
                format!(
                    "{item:?}: unknown key {name:?}; expected one of {}",
                    GridKey::all_names()
                )
            })?;
            if pairs.iter().any(|(k, _)| *k == key) {
                return Err(format!("{item:?}: {name} is given more than once"));
            }
            let value = GridValue::parse_cell(key, text)
                .map_err(|message| format!("{item:?}: {name} {message}"))?;
            pairs.push((key, value));
        }
        pairs.sort_by_key(|(k, _)| *k);
        Ok(GridPoint(pairs))
    }

    /// One cell per key of `keys`: this point's value, or `None` where it has none.
    pub fn cells(&self, keys: &[GridKey]) -> Vec<Option<String>> {
        keys.iter()
            .map(|key| {
                self.0
                    .iter()
                    .find(|(k, _)| k == key)
                    .map(|(_, v)| v.to_cell())
            })
            .collect()
    }

    /// The value this point gives `key`, if any.
    fn get(&self, key: GridKey) -> Option<&GridValue> {
        self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

/// A [`SweepError::Grid`] about `key` of `point` (its value as the point gives it).
fn grid_err(scenario: &Scenario, point: &GridPoint, key: GridKey, message: String) -> SweepError {
    SweepError::Grid {
        scene: scenario.name.clone(),
        key: key.name().to_owned(),
        value: point.get(key).map_or_else(String::new, GridValue::to_cell),
        message,
    }
}

/// The integer of a [`ValueKind::PositiveInt`] key as a 1-based index.
fn int(key: GridKey, value: &GridValue) -> Result<usize, String> {
    match value {
        GridValue::Int(i) if *i >= 1 => usize::try_from(*i).map_err(|_| "is too large".to_owned()),
        _ => Err(format!("must be {}", key.kind().expected())),
    }
}

/// The number of a [`ValueKind::NonNegative`] or [`ValueKind::Positive`] key, checked.
fn float(key: GridKey, value: &GridValue) -> Result<f64, String> {
    let x = match value {
        GridValue::Float(x) => *x,
        // An integer is a number too (a point built by hand).
        GridValue::Int(i) => *i as f64,
        _ => return Err(format!("must be {}", key.kind().expected())),
    };
    check_number(key.kind(), x)
}

/// Checks the scene's first hit against its robot and duration once the point changed it; the
/// error names the key to blame: the one the point set, else the one that made the scene's own
/// value wrong.
fn check_hit(s: &Scenario, point: &GridPoint) -> Result<(), (GridKey, String)> {
    let Some(ObstacleSpec::Hit {
        segment,
        disk,
        at_s,
        ..
    }) = s
        .obstacles
        .iter()
        .find(|o| matches!(o, ObstacleSpec::Hit { .. }))
    else {
        return Ok(());
    };
    let (segment, disk, at_s) = (*segment, *disk, *at_s);
    let n = s.robot.segments.len();
    if !(1..=n).contains(&segment) {
        return Err((
            GridKey::HitSegment,
            format!("no segment {segment}: the robot has segments 1 to {n}"),
        ));
    }
    let disks = s.robot.segments[segment - 1].disks;
    if !(1..=disks).contains(&disk) {
        let key = if point.get(GridKey::HitDisk).is_some() {
            GridKey::HitDisk
        } else {
            GridKey::HitSegment
        };
        return Err((
            key,
            format!(
                "no disk {disk} on segment {segment}: it has disks 1 to {disks} (0 is its base)"
            ),
        ));
    }
    if !(0.0..=s.duration_s).contains(&at_s) {
        return Err((
            GridKey::HitAtS,
            format!(
                "the hit at {at_s} s is outside the scene's duration_s = {} s",
                s.duration_s
            ),
        ));
    }
    Ok(())
}

/// Runs the trajectory of `s` `speed` times faster about its start, moving every hit instant
/// with it and keeping the rest after the motion.
fn speed_up(s: &mut Scenario, speed: f64) -> Result<(), String> {
    let end = s.trajectory.end_s();
    let t0 = match &mut s.trajectory {
        Trajectory::Quintic(q) => {
            q.duration_s /= speed;
            q.t_start_s
        }
        Trajectory::Waypoints { points } => {
            let t0 = points.first().map_or(0.0, |(t, _)| *t);
            for (t, _) in points.iter_mut() {
                *t = t0 + (*t - t0) / speed;
            }
            t0
        }
        Trajectory::TaskSpace(path) => {
            let t0 = path.points.first().map_or(0.0, |(t, _)| *t);
            for (t, _) in path.points.iter_mut() {
                *t = t0 + (*t - t0) / speed;
            }
            t0
        }
    };
    // The base moves with the segments: its waypoints sit on the same instants.
    for (t, _) in s.base_path.points.iter_mut() {
        *t = t0 + (*t - t0) / speed;
    }
    let new_end = s.trajectory.end_s();
    let duration_s = s.duration_s + (new_end - end);
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(format!(
            "the scene's duration_s would be {duration_s} s (the motion ends at {new_end} s \
             instead of {end} s); it must stay positive"
        ));
    }
    if duration_s > crate::scenario::MAX_DURATION_S {
        return Err(format!(
            "the scene's duration_s would be {duration_s} s (the motion ends at {new_end} s \
             instead of {end} s); it must stay at most {} s",
            crate::scenario::MAX_DURATION_S
        ));
    }
    s.duration_s = duration_s;
    for o in &mut s.obstacles {
        if let ObstacleSpec::Hit { at_s, .. } = o {
            *at_s = if *at_s < t0 {
                *at_s
            } else if *at_s <= end {
                t0 + (*at_s - t0) / speed
            } else {
                // At rest after the motion: the rest keeps its length.
                *at_s + (new_end - end)
            }
            .min(duration_s);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::scenario::Catalogue;

    fn scene(name: &str) -> Scenario {
        Catalogue::Embedded.load(name).unwrap()
    }

    fn point(items: &[&str]) -> GridPoint {
        let items: Vec<String> = items.iter().map(|s| s.to_string()).collect();
        GridPoint::parse_assignments(&items).unwrap()
    }

    fn first_hit(s: &Scenario) -> (usize, usize, f64) {
        s.obstacles
            .iter()
            .find_map(|o| match o {
                ObstacleSpec::Hit {
                    segment,
                    disk,
                    at_s,
                    ..
                } => Some((*segment, *disk, *at_s)),
                ObstacleSpec::Explicit(_) => None,
            })
            .unwrap()
    }

    fn quintic(s: &Scenario) -> &crate::synth::QuinticTrajectory {
        match &s.trajectory {
            Trajectory::Quintic(q) => q,
            Trajectory::Waypoints { .. } | Trajectory::TaskSpace(_) => panic!("a quintic"),
        }
    }

    /// A scene with two hits and an explicit obstacle on a waypoint trajectory.
    fn waypoint_scene() -> Scenario {
        let text = r#"
description = "Two hits and a sphere."
robot = "robots/bajo2012.toml"
duration_s = 6.0
[trajectory]
kind = "waypoints"
[[trajectory.waypoint]]
t_s = 1.0
psi_deg = [72, 0, 72, 0, 72, 45]
[[trajectory.waypoint]]
t_s = 3.0
psi_deg = [60, 10, 72, 0, 72, 45]
[[trajectory.waypoint]]
t_s = 5.0
psi_deg = [45, 45, 45, -45, 45, 45]
[[obstacle]]
kind = "sphere"
center_mm = [100, 0, 80]
radius_mm = 10
[[obstacle]]
hit = { segment = 2, disk = 4, at_s = 0.5 }
[[obstacle]]
hit = { segment = 1, disk = 5, at_s = 4.0 }
[[obstacle]]
hit = { segment = 3, disk = 2, at_s = 5.5 }
"#;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/wp.toml");
        Scenario::from_toml_str(text, &path).unwrap()
    }

    #[test]
    fn keys_are_named_as_the_spec_writes_them() {
        let names: Vec<&str> = GridKey::ALL.iter().map(|k| k.name()).collect();
        assert_eq!(
            names,
            [
                "hit_segment",
                "hit_disk",
                "hit_at_s",
                "speed",
                "preset",
                "jitter_mm",
                "jitter_deg",
                "friction",
                "compliance",
                "load_cells",
                "line_friction",
                "controller",
                "tip_payload_g",
                "fault",
                "fault_mm",
                "fault_deg"
            ]
        );
        for k in GridKey::ALL {
            assert_eq!(GridKey::parse(k.name()), Some(k));
        }
        assert_eq!(GridKey::parse("Speed"), None);
        assert_eq!(GridKey::parse("disk"), None);
    }

    #[test]
    fn cells_are_short_and_have_no_comma() {
        assert_eq!(GridValue::Int(5).to_cell(), "5");
        assert_eq!(GridValue::Float(8.0).to_cell(), "8");
        assert_eq!(GridValue::Float(0.25).to_cell(), "0.25");
        assert_eq!(GridValue::Float(0.1 + 0.2).to_cell(), "0.30000000000000004");
        assert_eq!(GridValue::Text("aurora".into()).to_cell(), "aurora");
        assert_eq!(GridValue::Compliance(None).to_cell(), "rigid");
        let c = Compliance {
            stiffness_n_m: 50.0,
            damping_n_s_m: 0.5,
        };
        assert_eq!(GridValue::Compliance(Some(c)).to_cell(), "k=50;c=0.5");
    }

    #[test]
    fn hit_keys_move_the_first_hit() {
        let s = scene("single-seg1");
        assert_eq!(first_hit(&s), (1, 5, 3.0));
        let t = point(&["hit_segment=2", "hit_disk=3", "hit_at_s=4.5"])
            .apply(&s)
            .unwrap();
        assert_eq!(first_hit(&t), (2, 3, 4.5));
        // Nothing else changes.
        assert_eq!(t.trajectory, s.trajectory);
        assert_eq!(t.duration_s, s.duration_s);
        assert_eq!(t.sensors, s.sensors);

        // Only the first hit of several.
        let w = waypoint_scene();
        let t = point(&["hit_disk=1"]).apply(&w).unwrap();
        let hits: Vec<(usize, usize)> = t
            .obstacles
            .iter()
            .filter_map(|o| match o {
                ObstacleSpec::Hit { segment, disk, .. } => Some((*segment, *disk)),
                ObstacleSpec::Explicit(_) => None,
            })
            .collect();
        assert_eq!(hits, [(2, 1), (1, 5), (3, 2)]);
    }

    #[test]
    fn a_hit_the_robot_cannot_take_is_a_grid_error() {
        let s = scene("single-seg1");
        let grid_err = |items: &[&str]| match point(items).apply(&s) {
            Err(SweepError::Grid {
                scene,
                key,
                value,
                message,
            }) => (scene, key, value, message),
            other => panic!("{items:?}: {other:?}"),
        };
        // Segment 1 of bajo2012 has 7 disks.
        let (name, key, value, message) = grid_err(&["hit_disk=8"]);
        assert_eq!(
            (name.as_str(), key.as_str(), value.as_str()),
            ("single-seg1", "hit_disk", "8")
        );
        assert!(message.contains("1 to 7"), "{message}");
        assert_eq!(grid_err(&["hit_segment=4"]).1, "hit_segment");
        // Segment 3 has 6 disks: the scene's own disk 5 fits, 7 does not.
        assert!(point(&["hit_segment=3"]).apply(&s).is_ok());
        let (_, key, value, _) = grid_err(&["hit_segment=3", "hit_disk=7"]);
        assert_eq!((key.as_str(), value.as_str()), ("hit_disk", "7"));
        assert_eq!(grid_err(&["hit_at_s=7.5"]).1, "hit_at_s");
        assert!(point(&["hit_at_s=7"]).apply(&s).is_ok());
        // A scene without a hit cannot take a hit key.
        let e = point(&["hit_disk=3"])
            .apply(&scene("free-motion"))
            .unwrap_err();
        assert!(e.to_string().contains("no hit obstacle"), "{e}");
        // A point built by hand is checked too.
        let bad = GridPoint(vec![(GridKey::Speed, GridValue::Float(-1.0))]);
        assert!(matches!(bad.apply(&s), Err(SweepError::Grid { .. })));
        let bad = GridPoint(vec![(GridKey::HitDisk, GridValue::Float(2.0))]);
        assert!(matches!(bad.apply(&s), Err(SweepError::Grid { .. })));
    }

    #[test]
    fn speed_scales_the_motion_about_its_start_and_moves_the_hit_with_it() {
        let s = scene("single-seg1");
        assert_eq!(
            (quintic(&s).t_start_s, quintic(&s).duration_s, s.duration_s),
            (1.0, 5.0, 7.0)
        );
        let t = point(&["speed=2"]).apply(&s).unwrap();
        assert_eq!(quintic(&t).t_start_s, 1.0);
        assert_eq!(quintic(&t).duration_s, 2.5);
        assert_eq!(first_hit(&t).2, 2.0);
        assert_eq!(t.duration_s, 4.5);
        // The same disk meets the rod at the same point of its path.
        assert_eq!(t.trajectory.at(2.0).0, s.trajectory.at(3.0).0);
        let slow = point(&["speed=0.5"]).apply(&s).unwrap();
        assert_eq!((quintic(&slow).duration_s, slow.duration_s), (10.0, 12.0));
        assert_eq!(first_hit(&slow).2, 5.0);

        // Waypoints: times about the first; hits before the start stay, hits in the rest
        // after the motion keep their distance to its end.
        let w = waypoint_scene();
        let t = point(&["speed=2"]).apply(&w).unwrap();
        let Trajectory::Waypoints { points } = &t.trajectory else {
            panic!("waypoints")
        };
        let times: Vec<f64> = points.iter().map(|(t, _)| *t).collect();
        assert_eq!(times, [1.0, 2.0, 3.0]);
        assert_eq!(t.duration_s, 4.0);
        let ats: Vec<f64> = t
            .obstacles
            .iter()
            .filter_map(|o| match o {
                ObstacleSpec::Hit { at_s, .. } => Some(*at_s),
                ObstacleSpec::Explicit(_) => None,
            })
            .collect();
        assert_eq!(ats, [0.5, 2.5, 3.5]);

        // Faster than the scene's length allows: its duration would not stay positive.
        let mut short = s.clone();
        short.duration_s = 2.0;
        short.obstacles.clear();
        let e = point(&["speed=10"]).apply(&short).unwrap_err();
        assert!(
            matches!(e, SweepError::Grid { ref key, .. } if key == "speed"),
            "{e:?}"
        );
    }

    #[test]
    fn preset_and_jitter_change_the_tracker() {
        let s = scene("single-seg1");
        assert_eq!(s.sensors.preset, "trakstar");
        let t = point(&["preset=Aurora"]).apply(&s).unwrap();
        assert_eq!(t.sensors.preset, "aurora");
        let aurora = TrackerPreset::aurora();
        assert_eq!(t.sensors.tracker.name, "aurora");
        assert_eq!(
            t.sensors.tracker.accuracy_position_m,
            aurora.accuracy_position_m
        );
        assert_eq!(
            t.sensors.tracker.jitter_position_m,
            aurora.jitter_position_m
        );
        // bajo2012's mounts name 80 Hz, which wins over the preset's 40 Hz.
        assert_eq!(t.sensors.tracker.rate_hz, 80.0);
        let mut unrated = s.clone();
        for m in &mut unrated.robot.sensors {
            m.rate_hz = None;
        }
        let t = point(&["preset=aurora"]).apply(&unrated).unwrap();
        assert_eq!(t.sensors.tracker.rate_hz, aurora.rate_hz);
        assert_ne!(t.sensors.tracker.rate_hz, s.sensors.tracker.rate_hz);

        // Jitter in SI, in the overrides and the tracker, on top of the new preset.
        let t = point(&["jitter_deg=0.5", "preset=aurora", "jitter_mm=0.3"])
            .apply(&s)
            .unwrap();
        assert_eq!(t.sensors.preset, "aurora");
        assert_eq!(t.sensors.overrides.jitter_position_m, Some(0.3e-3));
        assert_eq!(t.sensors.tracker.jitter_position_m, 0.3e-3);
        assert_eq!(
            t.sensors.overrides.jitter_rotation_rad,
            Some(0.5f64.to_radians())
        );
        assert_eq!(t.sensors.tracker.jitter_rotation_rad, 0.5f64.to_radians());
        assert_eq!(
            t.sensors.tracker.accuracy_position_m,
            aurora.accuracy_position_m
        );
    }

    /// `fault_mm` and `fault_deg` size the faults `fault` drew (applied after it, whatever the
    /// order written), only the sized classes, and nothing where there is none.
    #[test]
    fn fault_sizes_apply_to_the_points_jump_and_metal_faults() {
        let base = scene("free-motion");
        let s = point(&["fault_mm=2", "fault=jump", "fault_deg=1.2"])
            .apply(&base)
            .unwrap();
        assert_eq!(
            s.sensors.faults,
            [FaultSpec {
                magnitude_mm: Some(2.0),
                magnitude_deg: Some(1.2),
                ..FaultSpec::drawn(FaultKind::Jump)
            }]
        );
        let nan = point(&["fault=nan", "fault_mm=2"]).apply(&base).unwrap();
        assert_eq!(nan.sensors.faults, [FaultSpec::drawn(FaultKind::Nan)]);
        let none = point(&["fault_mm=2"]).apply(&base).unwrap();
        assert_eq!(none.sensors.faults, base.sensors.faults);
        let items = ["fault_mm=-1".to_string()];
        assert!(GridPoint::parse_assignments(&items).is_err());
    }

    /// `fault = "a+b"` puts both classes on one trial, in that order, each drawn; the sizes
    /// reach the sized ones; a bad part is named, and so is a value of too many.
    #[test]
    fn several_faults_join_with_a_plus() {
        let base = scene("free-motion");
        let s = point(&["fault=jump + dropout-burst", "fault_mm=3"])
            .apply(&base)
            .unwrap();
        assert_eq!(
            s.sensors.faults,
            [
                FaultSpec {
                    magnitude_mm: Some(3.0),
                    ..FaultSpec::drawn(FaultKind::Jump)
                },
                FaultSpec::drawn(FaultKind::DropoutBurst)
            ]
        );
        let e = check_fault("jump+nope").unwrap_err();
        assert!(e.contains("\"nope\"") && e.contains("joined by +"), "{e}");
        assert!(check_fault("none+jump").is_err());
        assert!(check_fault("nan+nan+nan+nan+nan")
            .unwrap_err()
            .contains("at most 4"));
        assert_eq!(fault_kinds("none").unwrap(), []);
    }

    #[test]
    fn a_scenes_own_overrides_stay_on_top_of_a_new_preset() {
        let mut s = scene("single-seg1");
        s.sensors.overrides.latency_s = Some(0.5);
        s.sensors.tracker.latency_s = 0.5;
        let t = point(&["preset=ideal"]).apply(&s).unwrap();
        assert_eq!(t.sensors.preset, "ideal");
        assert_eq!(t.sensors.tracker.latency_s, 0.5);
        assert_eq!(t.sensors.overrides, s.sensors.overrides);
    }

    #[test]
    fn friction_and_compliance_reach_every_obstacle() {
        for s in [scene("total-arm"), waypoint_scene()] {
            let t = point(&["friction=0.2", "compliance=k=50;c=0.5"])
                .apply(&s)
                .unwrap();
            let want = Some(Compliance {
                stiffness_n_m: 50.0,
                damping_n_s_m: 0.5,
            });
            assert!(t.obstacles.len() >= 3);
            for o in &t.obstacles {
                match o {
                    ObstacleSpec::Explicit(o) => {
                        assert_eq!((o.friction, o.compliance), (0.2, want));
                    }
                    ObstacleSpec::Hit {
                        friction,
                        compliance,
                        ..
                    } => assert_eq!((*friction, *compliance), (0.2, want)),
                }
            }
            let rigid = point(&["compliance=rigid"]).apply(&t).unwrap();
            for o in &rigid.obstacles {
                match o {
                    ObstacleSpec::Explicit(o) => assert_eq!(o.compliance, None),
                    ObstacleSpec::Hit { compliance, .. } => assert_eq!(*compliance, None),
                }
            }
        }
        let soft = scene("soft-obstacle");
        let t = point(&["compliance=rigid"]).apply(&soft).unwrap();
        assert!(matches!(
            t.obstacles[0],
            ObstacleSpec::Hit {
                compliance: None,
                ..
            }
        ));
    }

    #[test]
    fn points_for_skips_the_axes_that_do_not_apply() {
        let grid = vec![
            GridAxis {
                key: GridKey::HitDisk,
                values: vec![GridValue::Int(3), GridValue::Int(5)],
            },
            GridAxis {
                key: GridKey::Speed,
                values: vec![GridValue::Float(1.0), GridValue::Float(2.0)],
            },
            GridAxis {
                key: GridKey::Preset,
                values: vec![
                    GridValue::Text("trakstar".into()),
                    GridValue::Text("aurora".into()),
                ],
            },
            GridAxis {
                key: GridKey::Friction,
                values: vec![GridValue::Float(0.2)],
            },
        ];
        let keys: Vec<GridKey> = grid.iter().map(|a| a.key).collect();
        let cells = |s: &Scenario| -> Vec<Vec<Option<String>>> {
            points_for(&grid, s)
                .iter()
                .map(|p| p.cells(&keys))
                .collect()
        };
        let c = |v: &str| Some(v.to_owned());
        let free = scene("free-motion");
        assert_eq!(
            cells(&free),
            [
                [None, c("1"), c("trakstar"), None],
                [None, c("1"), c("aurora"), None],
                [None, c("2"), c("trakstar"), None],
                [None, c("2"), c("aurora"), None],
            ]
        );
        let hit = scene("single-seg1");
        let points = points_for(&grid, &hit);
        assert_eq!(points.len(), 8);
        // The first axis varies slowest.
        assert_eq!(
            points[0].cells(&keys),
            [c("3"), c("1"), c("trakstar"), c("0.2")]
        );
        assert_eq!(
            points[1].cells(&keys),
            [c("3"), c("1"), c("aurora"), c("0.2")]
        );
        assert_eq!(
            points[7].cells(&keys),
            [c("5"), c("2"), c("aurora"), c("0.2")]
        );
        for p in &points {
            p.apply(&hit).unwrap();
        }

        // No axis applies: one empty point; an empty grid too.
        let only_hits = &grid[..1];
        assert_eq!(points_for(only_hits, &free), [GridPoint::default()]);
        assert_eq!(points_for(&[], &free), [GridPoint::default()]);
        assert_eq!(GridPoint::default().apply(&free).unwrap(), free);

        // A trajectory that does not move takes no speed.
        let mut still = free.clone();
        if let Trajectory::Quintic(q) = &mut still.trajectory {
            q.psi_end = q.psi_start.clone();
        }
        assert!(!GridKey::Speed.applies_to(&still));
        assert!(GridKey::Speed.applies_to(&free));
        assert!(GridKey::Preset.applies_to(&still));
    }

    #[test]
    fn assignments_round_trip_through_cells() {
        let items = [
            "compliance=k=50;c=0.5",
            "hit_disk=3",
            "speed=0.5",
            "preset=AURORA",
            "jitter_mm=0.1",
            "jitter_deg=0.05",
            "friction=0",
            "hit_segment=2",
            "hit_at_s=2.5",
            "load_cells=HX711-tal220",
            "line_friction=0.15",
            "controller= tiered",
            "tip_payload_g=20",
            "fault= jump ",
            "fault_mm=2",
            "fault_deg=1.5",
        ];
        let p = point(&items);
        // In GridKey::ALL order, the preset in its canonical spelling.
        let cells: Vec<String> = p
            .cells(&GridKey::ALL)
            .into_iter()
            .map(Option::unwrap)
            .collect();
        assert_eq!(
            cells,
            [
                "2",
                "3",
                "2.5",
                "0.5",
                "aurora",
                "0.1",
                "0.05",
                "0",
                "k=50;c=0.5",
                "hx711-tal220",
                "0.15",
                "tiered",
                "20",
                "jump",
                "2",
                "1.5"
            ]
        );
        let again: Vec<String> = GridKey::ALL
            .iter()
            .zip(&cells)
            .map(|(k, v)| format!("{}={v}", k.name()))
            .collect();
        assert_eq!(GridPoint::parse_assignments(&again).unwrap(), p);
        assert_eq!(
            point(&["compliance=rigid"]).cells(&[GridKey::Compliance, GridKey::Speed]),
            [Some("rigid".to_owned()), None]
        );
        assert_eq!(
            point(&["compliance=k=20"]).cells(&[GridKey::Compliance]),
            [Some("k=20;c=0".to_owned())]
        );
        assert_eq!(point(&[]), GridPoint::default());
    }

    #[test]
    fn bad_assignments_name_the_item() {
        let err = |items: &[&str]| {
            let items: Vec<String> = items.iter().map(|s| s.to_string()).collect();
            GridPoint::parse_assignments(&items).unwrap_err()
        };
        assert_eq!(
            err(&["hit_disk=0"]),
            "\"hit_disk=0\": hit_disk must be a positive integer, got 0"
        );
        assert!(err(&["speed=1", "speed=2"]).contains("\"speed=2\": speed is given more than once"));
        assert!(err(&["disk=3"]).contains("unknown key \"disk\"; expected one of hit_segment"));
        assert!(err(&["speed"]).contains("expected KEY=VALUE"));
        assert!(err(&["speed=-1"]).contains("must be a positive number"));
        assert!(err(&["speed=fast"]).contains("must be a number > 0"));
        assert!(err(&["jitter_mm=-0.1"]).contains("must be zero or a positive number"));
        assert!(err(&["preset=polaris"]).contains("unknown tracker preset"));
        assert!(err(&["compliance=soft"]).contains("must be \"rigid\" or \"k=<N/m>;c=<N·s/m>\""));
        assert!(err(&["compliance=k=0;c=1"]).contains("stiffness must be a positive number"));
        assert!(err(&["compliance=k=1;c=-1"]).contains("damping must be zero or a positive"));
        assert!(err(&["compliance=c=1"]).contains("must be \"rigid\""));
        for bad in [
            "line_friction=1.5",
            "line_friction=-0.1",
            "line_friction=on",
        ] {
            assert!(
                err(&[bad]).contains("must be \"off\", \"robot\" or a Coulomb coefficient"),
                "{bad}: {}",
                err(&[bad])
            );
        }
        assert_eq!(
            err(&["controller=closed"]),
            "\"controller=closed\": controller unknown controller \"closed\": expected one of \
             open-loop, tiered"
        );
    }

    #[test]
    fn line_friction_sets_the_scenes_physics() {
        use crate::sim::{LineFriction, SimConfig};
        let free = scene("free-motion");
        assert_eq!(free.physics.line_friction, None);
        assert!(GridKey::LineFriction.applies_to(&free));
        for (text, want) in [
            ("0.15", LineFriction::Coulomb(0.15)),
            ("0", LineFriction::Coulomb(0.0)),
            ("robot", LineFriction::Robot),
            ("off", LineFriction::Off),
        ] {
            let s = point(&[&format!("line_friction={text}")])
                .apply(&free)
                .unwrap();
            assert_eq!(s.physics.line_friction, Some(want), "{text}");
            assert_eq!(s.physics.apply(SimConfig::default()).line_friction, want);
            // Nothing else changes.
            let mut back = s.clone();
            back.physics.line_friction = None;
            assert_eq!(back, free);
        }
        assert_eq!(
            point(&["line_friction=robot"]).cells(&[GridKey::LineFriction]),
            [Some("robot".to_owned())]
        );
    }

    #[test]
    fn controller_switches_the_scenes_controller() {
        use crate::control::{ControllerConfig, TieredGains};
        let s = scene("free-motion");
        assert!(GridKey::Controller.applies_to(&s));
        assert_eq!(s.controller, ControllerConfig::OpenLoop);
        let t = point(&["controller=tiered"]).apply(&s).unwrap();
        assert_eq!(
            t.controller,
            ControllerConfig::Tiered(TieredGains::default())
        );
        // Nothing else changes.
        let mut back = t.clone();
        back.controller = ControllerConfig::OpenLoop;
        assert_eq!(back, s);
        // A scene's own gains are kept; open-loop switches them off.
        let mut own = s.clone();
        let gains = TieredGains {
            kp_per_s: 2.0,
            ..TieredGains::default()
        };
        own.controller = ControllerConfig::Tiered(gains);
        let t = point(&["controller=tiered"]).apply(&own).unwrap();
        assert_eq!(t.controller, ControllerConfig::Tiered(gains));
        let t = point(&["controller=open-loop"]).apply(&own).unwrap();
        assert_eq!(t.controller, ControllerConfig::OpenLoop);
        let bad = GridPoint(vec![(GridKey::Controller, GridValue::Float(1.0))]);
        assert!(matches!(bad.apply(&s), Err(SweepError::Grid { .. })));
    }
}
