//! Checks the raw description against the rules a real robot obeys and converts it to SI.
//!
//! Rules are checked in file order and the first broken one is reported, pointing at the value
//! that breaks it. Messages quote the value in the file's own units.

use std::ops::Range;
use std::path::Path;

use crate::text_pos::SpannedChecks;

use crate::math::{Iso3, Quat, Vec3};

use super::error::{line_column, RobotError};
use super::model::{
    Actuation, ActuatorKind, BaseSpec, Detection, Drive, GuardSpec, Robot, Routing, Segment,
    SensorMount, Skeleton, DEFAULT_TENDON_MAX_TENSION_N,
};
use super::schema::{RawActuation, RawBase, RawDetection, RawRobot, RawSegment, RawSensor};
use toml::Spanned;

const MM: f64 = 1e-3;

/// Largest rotation-vector angle accepted for a sensor mount, degrees: one full turn. Anything
/// larger is certainly a typo.
const MAX_ROTATION_DEG: f64 = 360.0;

/// Largest Coulomb coefficient accepted for a line in its holes: above 1 no dry or lubricated
/// metal or polymer pair (dry steel on steel ≈ 0.6), so certainly a typo.
const MAX_LINE_FRICTION: f64 = 1.0;

/// Creep bounds accepted, mm: over the rigid check's 5 mm, which sees a sensor that far off its
/// disk along the chord already, the creep check would be off; under a tenth of a millimetre
/// (a fifth of what the trakSTAR's jitter allows it) it would read a noise-free tracker's
/// rounding and a robot's own shape as slides.
const MIN_CREEP_BOUND_MM: f64 = 0.1;
const MAX_CREEP_BOUND_MM: f64 = 5.0;

/// Builds [`RobotError::Invalid`] values for one file.
struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl SpannedChecks for Ctx<'_> {
    type Error = RobotError;

    fn err(&self, span: Range<usize>, field: &str, message: String) -> RobotError {
        let (line, column) = line_column(self.text, span.start);
        RobotError::Invalid {
            path: self.path.to_path_buf(),
            line,
            column,
            field: field.to_owned(),
            message,
        }
    }
}

/// Validates `raw` (parsed from `text`) and converts it to the SI [`Robot`].
pub(crate) fn build(raw: RawRobot, text: &str, path: &Path) -> Result<Robot, RobotError> {
    let cx = Ctx { text, path };

    if raw.name.get_ref().trim().is_empty() {
        return Err(cx.err(
            raw.name.span(),
            "name",
            "must not be empty (it names the robot in reports and recordings)".into(),
        ));
    }

    let raw_segments = match raw.segment {
        Some(s) if !s.get_ref().is_empty() => s.into_inner(),
        Some(s) => {
            return Err(cx.err(
                s.span(),
                "segment",
                "a robot needs at least one [[segment]]".into(),
            ))
        }
        None => {
            return Err(cx.err(
                0..0,
                "segment",
                "a robot needs at least one [[segment]] table, found none".into(),
            ))
        }
    };

    let mut segments: Vec<Segment> = Vec::with_capacity(raw_segments.len());
    for (i, seg) in raw_segments.iter().enumerate() {
        let s = segment(&cx, seg.get_ref(), i + 1, &segments)?;
        segments.push(s);
    }

    let mut sensors: Vec<SensorMount> = Vec::with_capacity(raw.sensor.len());
    for (i, s) in raw.sensor.iter().enumerate() {
        let m = sensor(&cx, s.get_ref(), i + 1, segments.len(), &sensors)?;
        sensors.push(m);
    }

    let base = match &raw.base {
        Some(b) => Some(base(&cx, b)?),
        None => None,
    };

    let guard = match raw.guard.as_ref().and_then(|g| g.creep_bound_mm.as_ref()) {
        Some(v) => {
            let mm = *v.get_ref();
            if !(MIN_CREEP_BOUND_MM..=MAX_CREEP_BOUND_MM).contains(&mm) {
                return Err(cx.err(
                    v.span(),
                    "guard.creep_bound_mm",
                    format!(
                        "must be within [{MIN_CREEP_BOUND_MM}, {MAX_CREEP_BOUND_MM}] mm (under \
                         it a noise-free tracker's rounding would trip the check; over it the \
                         check is off), got {}",
                        crate::text_pos::shown(mm)
                    ),
                ));
            }
            GuardSpec {
                creep_bound_m: mm * MM,
            }
        }
        None => GuardSpec::default(),
    };

    Ok(Robot {
        name: raw.name.into_inner(),
        description: raw.description.unwrap_or_default(),
        segments,
        sensors,
        base,
        guard,
    })
}

/// `[base]`: an insertion range `[d_min, d_max]` in mm (0 ≤ d_min < d_max) and/or `roll = true`;
/// a table that actuates nothing is refused (leave it out for a fixed base).
fn base(cx: &Ctx<'_>, raw: &Spanned<RawBase>) -> Result<BaseSpec, RobotError> {
    let b = raw.get_ref();
    let insertion_range_m = match &b.insertion_mm {
        Some(v) => {
            let [lo, hi] = *v.get_ref();
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                return Err(cx.err(
                    v.span(),
                    "base.insertion_mm",
                    format!(
                        "must be [d_min, d_max] with 0 ≤ d_min < d_max, finite (mm), got \
                         [{lo}, {hi}]"
                    ),
                ));
            }
            Some((lo * MM, hi * MM))
        }
        None => None,
    };
    let roll = b.roll.as_ref().is_some_and(|r| *r.get_ref());
    if insertion_range_m.is_none() && !roll {
        return Err(cx.err(
            raw.span(),
            "base",
            "actuates nothing: give insertion_mm = [d_min, d_max] and/or roll = true (leave \
             [base] out for a fixed base)"
                .into(),
        ));
    }
    Ok(BaseSpec {
        insertion_range_m,
        roll,
    })
}

/// Segment k (1-based); `proximal` are the already validated segments 1..k.
fn segment(
    cx: &Ctx<'_>,
    raw: &RawSegment,
    k: usize,
    proximal: &[Segment],
) -> Result<Segment, RobotError> {
    let f = |key: &str| format!("segment[{k}].{key}");

    let length_mm = cx.positive(&raw.length_mm, &f("length_mm"))?;

    let disks_i = *raw.disks.get_ref();
    if disks_i < 1 {
        return Err(cx.err(
            raw.disks.span(),
            &f("disks"),
            format!("must be at least 1 (the end disk), got {disks_i}"),
        ));
    }
    let disks = usize::try_from(disks_i).unwrap_or(usize::MAX);

    let height_mm = cx.positive(&raw.disk_height_mm, &f("disk_height_mm"))?;
    let pitch_mm = length_mm / disks as f64;
    if height_mm >= pitch_mm {
        return Err(cx.err(
            raw.disk_height_mm.span(),
            &f("disk_height_mm"),
            format!(
                "must be less than the disk pitch L/N = {length_mm}/{disks} = {pitch_mm:.4} mm \
                 (disks must not overlap), got {height_mm}"
            ),
        ));
    }

    let radius_mm = cx.positive(&raw.disk_radius_mm, &f("disk_radius_mm"))?;
    let ei = cx.positive(&raw.bending_stiffness_n_m2, &f("bending_stiffness_n_m2"))?;

    let gap_limit_rad = match &raw.gap_limit_deg {
        None => None,
        Some(g) => {
            let x = *g.get_ref();
            if !(x > 0.0 && x <= 90.0) {
                return Err(cx.err(
                    g.span(),
                    &f("gap_limit_deg"),
                    format!("must be in (0, 90] degrees, got {x}"),
                ));
            }
            Some(x.to_radians())
        }
    };

    let skeleton = raw
        .skeleton
        .as_ref()
        .map_or(Skeleton::Ball, |s| *s.get_ref());
    if let (Skeleton::Scd, Some(s)) = (skeleton, &raw.skeleton) {
        if disks % 2 != 0 {
            return Err(cx.err(
                s.span(),
                &f("skeleton"),
                format!(
                    "an \"scd\" segment's gaps come in crossed pairs (one about x, one about y), \
                     so it needs an even number of disks, got disks = {disks}"
                ),
            ));
        }
    }

    let actuation = actuation(cx, &raw.actuation, k, radius_mm, proximal)?;
    let detection = detection(cx, &raw.detection, k)?;

    Ok(Segment {
        length_m: length_mm * MM,
        disks,
        disk_height_m: height_mm * MM,
        disk_radius_m: radius_mm * MM,
        bending_stiffness_n_m2: ei,
        gap_limit_rad,
        skeleton,
        actuation,
        detection,
    })
}

fn actuation(
    cx: &Ctx<'_>,
    raw: &RawActuation,
    k: usize,
    disk_radius_mm: f64,
    proximal: &[Segment],
) -> Result<Actuation, RobotError> {
    let f = |key: &str| format!("segment[{k}].actuation.{key}");
    let kind = *raw.kind.get_ref();
    let drive = *raw.drive.get_ref();
    let routing = *raw.routing.get_ref();

    let count_i = *raw.count.get_ref();
    if count_i < 3 {
        let why = match kind {
            ActuatorKind::Backbone => {
                "at least 3 backbones are needed so that eq (13)'s cosines cos(δ + β_i) span the \
                 bending plane (with 2 at 180° the segment bends in one plane only)"
            }
            ActuatorKind::Tendon => {
                "at least 3 tendons are needed so that eq (13)'s cosines cos(δ + β_i) span the \
                 bending plane and every bending direction has a tendon on its inner side to \
                 pull"
            }
        };
        return Err(cx.err(
            raw.count.span(),
            &f("count"),
            format!("{why}; got {count_i}"),
        ));
    }
    let count = usize::try_from(count_i).unwrap_or(usize::MAX);

    let r_mm = cx.positive(&raw.pitch_radius_mm, &f("pitch_radius_mm"))?;
    if r_mm >= disk_radius_mm {
        return Err(cx.err(
            raw.pitch_radius_mm.span(),
            &f("pitch_radius_mm"),
            format!(
                "must be less than the disk radius {disk_radius_mm} mm (the holes must lie \
                 inside the disks), got {r_mm}"
            ),
        ));
    }
    if routing == Routing::Offset {
        // The actuators pass through every proximal segment at the same radius.
        if let Some((j, p)) = proximal
            .iter()
            .enumerate()
            .find(|(_, p)| r_mm * MM >= p.disk_radius_m)
        {
            return Err(cx.err(
                raw.pitch_radius_mm.span(),
                &f("pitch_radius_mm"),
                format!(
                    "with routing \"offset\" the actuators pass through segment {} whose disk \
                     radius is {} mm: the pitch radius must be less, got {r_mm}",
                    j + 1,
                    p.disk_radius_m / MM
                ),
            ));
        }
    }

    let phase_deg = cx.finite(&raw.phase_deg, &f("phase_deg"))?;

    if kind == ActuatorKind::Tendon && drive == Drive::PushPull {
        return Err(cx.err(
            raw.drive.span(),
            &f("drive"),
            "a tendon cannot push: use drive = \"pull-only\" or kind = \"backbone\"".into(),
        ));
    }

    let line_friction = match &raw.line_friction {
        Some(v) => {
            let mu = *v.get_ref();
            if !(0.0..=MAX_LINE_FRICTION).contains(&mu) {
                return Err(cx.err(
                    v.span(),
                    &f("line_friction"),
                    format!(
                        "the Coulomb coefficient of a line sliding in its holes must be in \
                         [0, {MAX_LINE_FRICTION}] (dry steel on steel is about 0.6), got {mu}"
                    ),
                ));
            }
            mu
        }
        None => 0.0,
    };
    let line_viscous_n_s_m = match &raw.line_viscous_n_s_m {
        Some(v) => cx.non_negative(v, &f("line_viscous_n_s_m"))?,
        None => 0.0,
    };
    let max_tension_n = match (&raw.max_tension_n, drive) {
        (Some(v), _) => cx.positive(v, &f("max_tension_n"))?,
        (None, Drive::PullOnly) => DEFAULT_TENDON_MAX_TENSION_N,
        (None, Drive::PushPull) => f64::INFINITY,
    };

    Ok(Actuation {
        kind,
        count,
        pitch_radius_m: r_mm * MM,
        phase_rad: phase_deg.to_radians(),
        routing,
        drive,
        line_friction,
        line_viscous_n_s_m,
        max_tension_n,
    })
}

fn detection(cx: &Ctx<'_>, raw: &RawDetection, k: usize) -> Result<Detection, RobotError> {
    let f = |key: &str| format!("segment[{k}].detection.{key}");
    let eps_mm = cx.positive(&raw.epsilon_mm, &f("epsilon_mm"))?;
    let zeta = cx.non_negative(&raw.zeta_rad_s, &f("zeta_rad_s"))?;
    let window = cx.positive(&raw.window_s, &f("window_s"))?;
    Ok(Detection {
        epsilon_m: eps_mm * MM,
        zeta_rad_s: zeta,
        window_s: window,
    })
}

/// The `i`-th `[[sensor]]` table (1-based); `earlier` are the sensors already accepted.
fn sensor(
    cx: &Ctx<'_>,
    raw: &RawSensor,
    i: usize,
    n_segments: usize,
    earlier: &[SensorMount],
) -> Result<SensorMount, RobotError> {
    let f = |key: &str| format!("sensor[{i}].{key}");

    let id_i = *raw.id.get_ref();
    let id = match usize::try_from(id_i) {
        Ok(id) if id <= n_segments => id,
        _ => {
            return Err(cx.err(
                raw.id.span(),
                &f("id"),
                format!(
                    "must be 0 (base) to {n_segments} (end disk of segment {n_segments}), \
                     got {id_i}"
                ),
            ))
        }
    };
    if let Some(j) = earlier.iter().position(|s| s.id == id) {
        return Err(cx.err(
            raw.id.span(),
            &f("id"),
            format!("sensor id {id} is already used by sensor[{}]", j + 1),
        ));
    }

    let t_mm = match &raw.offset_mm {
        Some(v) => cx.finite3(v, &f("offset_mm"))?,
        None => Vec3::zeros(),
    };
    let rot_deg = match &raw.rotation_deg {
        Some(v) => {
            let r = cx.finite3(v, &f("rotation_deg"))?;
            let angle = r.norm();
            // Finite components: the norm is finite or, on overflow, +inf; never NaN.
            if angle > MAX_ROTATION_DEG {
                return Err(cx.err(
                    v.span(),
                    &f("rotation_deg"),
                    format!(
                        "the rotation vector's angle must be at most {MAX_ROTATION_DEG}°, \
                         got {angle}°"
                    ),
                ));
            }
            r
        }
        None => Vec3::zeros(),
    };
    let rate_hz = match &raw.rate_hz {
        Some(v) => Some(cx.positive(v, &f("rate_hz"))?),
        None => None,
    };
    // One tracker samples all its sensors together, on one clock.
    if let (Some(v), Some(rate)) = (&raw.rate_hz, rate_hz) {
        if let Some((j, other)) = earlier
            .iter()
            .enumerate()
            .find_map(|(j, s)| s.rate_hz.filter(|r| *r != rate).map(|r| (j, r)))
        {
            return Err(cx.err(
                v.span(),
                &f("rate_hz"),
                format!(
                    "{rate} Hz differs from sensor[{}]'s {other} Hz: one tracker samples all \
                     its sensors at one rate",
                    j + 1
                ),
            ));
        }
    }

    let offset = Iso3::from_parts(
        (t_mm * MM).into(),
        Quat::from_scaled_axis(rot_deg.map(f64::to_radians)),
    );
    Ok(SensorMount {
        id,
        offset,
        rate_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = r#"
name = "one"
[[segment]]
length_mm = 50.0
disks = 5
disk_height_mm = 3.0
disk_radius_mm = 4.0
bending_stiffness_n_m2 = 6.0e-4
[segment.actuation]
kind = "tendon"
count = 3
pitch_radius_mm = 3.0
phase_deg = 90.0
routing = "offset"
drive = "pull-only"
[segment.detection]
epsilon_mm = 10.0
zeta_rad_s = 0.0
window_s = 0.5
[[sensor]]
id = 1
offset_mm = [0.0, 0.0, 5.0]
rotation_deg = [90.0, 0.0, 0.0]
"#;

    fn load(text: &str) -> Result<Robot, RobotError> {
        let raw = super::super::schema::parse(text, Path::new("t.toml"))?;
        build(raw, text, Path::new("t.toml"))
    }

    #[test]
    fn converts_file_units_to_si() {
        let r = load(ONE).unwrap();
        let s = &r.segments[0];
        assert!((s.length_m - 0.05).abs() < 1e-15);
        assert!((s.disk_height_m - 0.003).abs() < 1e-15);
        assert!((s.actuation.phase_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((s.detection.epsilon_m - 0.01).abs() < 1e-15);
        let m = r.sensor(1).unwrap();
        // 5 mm along the disk's z; 90° about x maps the sensor's z onto the disk's −y.
        assert!((m.offset.translation.vector - Vec3::new(0.0, 0.0, 0.005)).norm() < 1e-15);
        assert!((m.offset.rotation * Vec3::z() + Vec3::y()).norm() < 1e-12);
        assert_eq!(m.rate_hz, None);
    }

    #[test]
    fn huge_integers_are_rejected_or_accepted_without_panicking() {
        // 2^63 - 1 disks: the pitch is tiny, so the height check rejects it.
        let text = ONE.replace("disks = 5", &format!("disks = {}", i64::MAX));
        match load(&text) {
            Err(RobotError::Invalid { field, .. }) => {
                assert_eq!(field, "segment[1].disk_height_mm")
            }
            other => panic!("{other:?}"),
        }
        let text = ONE.replace("count = 3", &format!("count = {}", i64::MAX));
        let r = load(&text).unwrap();
        assert!(r.segments[0].actuation.angle_rad(1).is_finite());
        let text = ONE.replace("id = 1", &format!("id = {}", i64::MIN));
        assert!(matches!(load(&text), Err(RobotError::Invalid { .. })));
    }

    #[test]
    fn the_first_broken_rule_in_file_order_is_reported() {
        let text = ONE
            .replace("length_mm = 50.0", "length_mm = -1.0")
            .replace("count = 3", "count = 1");
        match load(&text) {
            Err(RobotError::Invalid {
                field,
                line,
                column,
                ..
            }) => {
                assert_eq!(
                    (field.as_str(), line, column),
                    ("segment[1].length_mm", 4, 13)
                )
            }
            other => panic!("{other:?}"),
        }
    }
}
