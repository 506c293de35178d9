//! `[sensors]`: the tracker preset, its overrides and the sensors a scene adds to its robot.

use toml::Spanned;

use crate::math::Iso3;
use crate::robot::{Robot, SensorMount};
use crate::sensors::{FaultKind, FaultSpec, LoadCellPreset, TrackerPreset};

use super::ctx::{Ctx, MM};
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{SensorOverrides, SensorSpec, DEFAULT_SENSOR_PRESET};
use crate::scenario::schema::{RawFault, RawSensors};
use crate::text_pos::SpannedChecks;

pub(super) fn sensors(
    cx: &Ctx<'_>,
    raw: &RawSensors,
    robot: &Robot,
) -> Result<SensorSpec, ScenarioError> {
    let n = robot.n_segments();
    let preset = raw
        .preset
        .as_ref()
        .map_or(DEFAULT_SENSOR_PRESET, |p| p.get_ref().as_str());
    type Check<'c> = &'c dyn Fn(&Spanned<f64>, &str) -> Result<f64, ScenarioError>;
    let opt = |v: &Option<Spanned<f64>>, key: &str, check: Check<'_>, scale: f64| {
        v.as_ref()
            .map(|v| check(v, &format!("sensors.{key}")).map(|x| x * scale))
            .transpose()
    };
    let pos = |v: &Spanned<f64>, f: &str| cx.positive(v, f);
    let nonneg = |v: &Spanned<f64>, f: &str| cx.non_negative(v, f);
    let prob = |v: &Spanned<f64>, f: &str| cx.probability(v, f);
    let deg = 1f64.to_radians();
    let overrides = SensorOverrides {
        rate_hz: opt(&raw.rate_hz, "rate_hz", &pos, 1.0)?,
        jitter_position_m: opt(&raw.jitter_position_mm, "jitter_position_mm", &nonneg, MM)?,
        jitter_rotation_rad: opt(
            &raw.jitter_rotation_deg,
            "jitter_rotation_deg",
            &nonneg,
            deg,
        )?,
        accuracy_position_m: opt(
            &raw.accuracy_position_mm,
            "accuracy_position_mm",
            &nonneg,
            MM,
        )?,
        accuracy_rotation_rad: opt(
            &raw.accuracy_rotation_deg,
            "accuracy_rotation_deg",
            &nonneg,
            deg,
        )?,
        latency_s: opt(&raw.latency_s, "latency_s", &nonneg, 1.0)?,
        dropout_probability: opt(&raw.dropout_probability, "dropout_probability", &prob, 1.0)?,
        quantization_position_m: opt(
            &raw.quantization_position_mm,
            "quantization_position_mm",
            &nonneg,
            MM,
        )?,
        quantization_rotation_rad: opt(
            &raw.quantization_rotation_deg,
            "quantization_rotation_deg",
            &nonneg,
            deg,
        )?,
    };
    let mut add_mounts = Vec::new();
    if let Some(list) = &raw.add_mounts {
        for (i, id) in list.get_ref().iter().enumerate() {
            let v = *id.get_ref();
            let field = format!("sensors.add_mounts[{}]", i + 1);
            if v < 0 || v as usize > n {
                return Err(cx.err(
                    id.span(),
                    &field,
                    format!(
                        "sensor id {v} out of range: 0 (base) to {n} (end disk of segment {n})"
                    ),
                ));
            }
            if robot.sensor(v as usize).is_some() || add_mounts.contains(&(v as usize)) {
                return Err(cx.err(
                    id.span(),
                    &field,
                    format!("sensor id {v} is already mounted (by the robot file or this list)"),
                ));
            }
            add_mounts.push(v as usize);
        }
    }
    let mut spec = SensorSpec::resolve(preset, overrides, add_mounts, robot).ok_or_else(|| {
        let span = raw.preset.as_ref().map_or(0..0, |p| p.span());
        cx.err(
            span,
            "sensors.preset",
            format!(
                "unknown preset {preset:?}: expected one of {:?}",
                TrackerPreset::names()
            ),
        )
    })?;
    if let Some(name) = &raw.load_cells {
        spec.load_cells = load_cells(name.get_ref())
            .map_err(|message| cx.err(name.span(), "sensors.load_cells", message))?;
    }
    if let Some(list) = &raw.fault {
        for (i, f) in list.get_ref().iter().enumerate() {
            spec.faults
                .push(fault(cx, f.get_ref(), i + 1, robot, &spec.add_mounts)?);
        }
    }
    Ok(spec)
}

/// `[[sensors.fault]]` number `n` (from 1).
fn fault(
    cx: &Ctx<'_>,
    raw: &RawFault,
    n: usize,
    robot: &Robot,
    add_mounts: &[usize],
) -> Result<FaultSpec, ScenarioError> {
    let field = |key: &str| format!("sensors.fault[{n}].{key}");
    let kind = FaultKind::parse(raw.kind.get_ref()).ok_or_else(|| {
        cx.err(
            raw.kind.span(),
            &field("kind"),
            format!(
                "unknown fault {:?}: expected one of {:?}",
                raw.kind.get_ref(),
                FaultKind::ALL.map(FaultKind::name)
            ),
        )
    })?;
    let sensor = match &raw.sensor {
        None => None,
        Some(id) => {
            let v = *id.get_ref();
            let mounted = usize::try_from(v)
                .is_ok_and(|u| robot.sensor(u).is_some() || add_mounts.contains(&u));
            if !mounted {
                return Err(cx.err(
                    id.span(),
                    &field("sensor"),
                    format!("no sensor {v} is mounted (the robot file's or `add_mounts`)"),
                ));
            }
            Some(v as usize)
        }
    };
    let nonneg = |v: &Option<toml::Spanned<f64>>, key: &str| {
        v.as_ref()
            .map(|v| cx.non_negative(v, &field(key)))
            .transpose()
    };
    let duration_s = raw
        .duration_s
        .as_ref()
        .map(|v| cx.positive(v, &field("duration_s")))
        .transpose()?;
    if let (FaultKind::Jump, Some(d)) = (kind, &raw.duration_s) {
        return Err(cx.err(
            d.span(),
            &field("duration_s"),
            "a jump has no duration: the offset stays".into(),
        ));
    }
    for (v, key) in [
        (&raw.magnitude_mm, "magnitude_mm"),
        (&raw.magnitude_deg, "magnitude_deg"),
    ] {
        if let (false, Some(v)) = (kind.is_sized(), v) {
            return Err(cx.err(
                v.span(),
                &field(key),
                format!(
                    "only a jump, a metal or a creep fault has a size, not {}",
                    kind.name()
                ),
            ));
        }
    }
    Ok(FaultSpec {
        kind,
        sensor,
        start_s: nonneg(&raw.start_s, "start_s")?,
        duration_s,
        magnitude_mm: nonneg(&raw.magnitude_mm, "magnitude_mm")?,
        magnitude_deg: nonneg(&raw.magnitude_deg, "magnitude_deg")?,
    })
}

/// The load cells `name` names: a preset, or none for `"none"`.
pub(crate) fn load_cells(name: &str) -> Result<Option<LoadCellPreset>, String> {
    if name.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    LoadCellPreset::named(name).map(Some).ok_or_else(|| {
        format!(
            "unknown load-cell preset {name:?}: expected \"none\" or one of {:?}",
            LoadCellPreset::names()
        )
    })
}

/// `robot` with the sensors a scene adds: identity offsets, sampled with the robot's own sensors
/// (one tracker, one clock).
pub(super) fn with_mounts(mut robot: Robot, add_mounts: &[usize]) -> Robot {
    let rate_hz = robot.sensor_rate_hz();
    for &id in add_mounts {
        robot.sensors.push(SensorMount {
            id,
            offset: Iso3::identity(),
            rate_hz,
        });
    }
    robot
}
