//! Writing [`Sample`]s as a replay log that [`read_log`](super::read_log) reads back identically.
//!
//! Columns: `t`, then per segment k = 1..=n `theta_l.k`, `delta.k`, `theta_l_dot.k`,
//! `delta_dot.k`, then `base.insertion`, `base.roll`, `base.insertion_dot`, `base.roll_dot` where
//! some sample's base joints are not zero, then per sensor that has a pose in at least one sample `sensor<s>.x`, `.y`,
//! `.z`, `.qw`, `.qx`, `.qy`, `.qz`, then per sensor with a distortion indicator in at least one
//! sample `sensor<s>.indicator`. A dropout is 7 empty cells; a missing indicator one.
//!
//! Numbers are written in Rust's shortest round-trip form: `{}` for magnitudes in
//! [1e-5, 1e16) and zero, `{:e}` otherwise (so 1e-300 is `1e-300`, not 300 zeros); both parse
//! back to the same bits.

use std::io::Write;
use std::path::Path;

use super::error::LogError;
use super::log_read::{
    indicator_column, segment_columns, sensor_columns, BASE_COLUMNS, MAX_ABS_VALUE,
};
use crate::sample::{BaseJoints, BaseRates, Sample};

/// Writes the header and one row per sample to `w`.
///
/// The samples are checked first, so that nothing is written for a log that would not read
/// back: each must have `psi` and `psi_dot` of length `n_segments`, at most `n_segments + 1`
/// sensors (missing ones are absent), finite values, and strictly increasing `t_s`
/// ([`LogError::InvalidSample`]). An empty slice writes a header only (which reads back as
/// [`LogError::NoSamples`]).
pub fn write_log<W: Write>(w: W, samples: &[Sample], n_segments: usize) -> Result<(), LogError> {
    check(samples, n_segments)?;
    write_checked(w, Path::new("<writer>"), samples, n_segments)
}

/// [`write_log`] to a file at `path`, written whole: the log goes to a temporary file beside
/// it that is then renamed into place, so a crash or a full disk never leaves a log that looks
/// complete.
pub fn write_log_file(path: &Path, samples: &[Sample], n_segments: usize) -> Result<(), LogError> {
    check(samples, n_segments)?;
    let mut bytes = Vec::new();
    write_checked(&mut bytes, path, samples, n_segments)?;
    crate::results::write_atomic(path, &bytes).map_err(|e| LogError::Io {
        path: path.to_path_buf(),
        source: e.into_io(),
    })
}

/// Writes samples that passed [`check`].
fn write_checked<W: Write>(
    w: W,
    destination: &Path,
    samples: &[Sample],
    n: usize,
) -> Result<(), LogError> {
    // Sensors with a pose in some sample (`check` bounded every `sensors.len()` by n + 1).
    let max_sensors = samples.iter().map(|x| x.sensors.len()).max().unwrap_or(0);
    let present: Vec<usize> = (0..max_sensors)
        .filter(|&s| {
            samples
                .iter()
                .any(|x| x.sensors.get(s).is_some_and(|p| p.is_some()))
        })
        .collect();
    let max_indicators = samples
        .iter()
        .map(|x| x.indicators.len())
        .max()
        .unwrap_or(0);
    let with_indicator: Vec<usize> = (0..max_indicators)
        .filter(|&s| {
            samples
                .iter()
                .any(|x| x.indicators.get(s).is_some_and(|q| q.is_some()))
        })
        .collect();

    let io_error = |e: csv::Error| {
        let message = e.to_string();
        match e.into_kind() {
            csv::ErrorKind::Io(source) => LogError::Io {
                path: destination.to_path_buf(),
                source,
            },
            _ => LogError::Csv {
                source_name: destination.display().to_string(),
                line: None,
                message,
            },
        }
    };
    let mut wtr = csv::WriterBuilder::new().has_headers(false).from_writer(w);

    // The base columns only where the base moves, so a fixed-base log is as it always was.
    let with_base = samples
        .iter()
        .any(|x| x.base != BaseJoints::default() || x.base_dot != BaseRates::default());
    let mut row: Vec<String> = vec!["t".to_owned()];
    for k in 1..=n {
        row.extend(segment_columns(k));
    }
    if with_base {
        row.extend(BASE_COLUMNS.map(str::to_owned));
    }
    for &s in &present {
        row.extend(sensor_columns(s));
    }
    row.extend(with_indicator.iter().map(|&s| indicator_column(s)));
    wtr.write_record(&row).map_err(io_error)?;

    for sample in samples {
        row.clear();
        row.push(number(sample.t_s));
        for (psi, psi_dot) in sample.psi.iter().zip(&sample.psi_dot) {
            row.push(number(psi.theta_l));
            row.push(number(psi.delta));
            row.push(number(psi_dot.theta_l_dot));
            row.push(number(psi_dot.delta_dot));
        }
        if with_base {
            for v in base_values(sample) {
                row.push(number(v));
            }
        }
        for &s in &present {
            match sample.sensors.get(s).copied().flatten() {
                Some(pose) => {
                    let p = pose.translation.vector;
                    let q = pose.rotation;
                    for v in [p.x, p.y, p.z, q.w, q.i, q.j, q.k] {
                        row.push(number(v));
                    }
                }
                None => row.extend(std::iter::repeat_n(String::new(), 7)),
            }
        }
        for &s in &with_indicator {
            row.push(
                sample
                    .indicators
                    .get(s)
                    .copied()
                    .flatten()
                    .map_or_else(String::new, number),
            );
        }
        wtr.write_record(&row).map_err(io_error)?;
    }
    wtr.flush().map_err(|source| LogError::Io {
        path: destination.to_path_buf(),
        source,
    })
}

/// The base columns' values of `x`: d, φ, ḋ, φ̇.
fn base_values(x: &Sample) -> [f64; 4] {
    [
        x.base.insertion_m,
        x.base.roll_rad,
        x.base_dot.insertion_m_s,
        x.base_dot.roll_rad_s,
    ]
}

/// Shortest text that parses back to exactly `v` (finite).
fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A robot quantity the reader takes back: finite and within ±[`MAX_ABS_VALUE`].
fn admissible(v: &f64) -> bool {
    v.is_finite() && v.abs() <= MAX_ABS_VALUE
}

fn check(samples: &[Sample], n: usize) -> Result<(), LogError> {
    let invalid = |index: usize, message: String| LogError::InvalidSample { index, message };
    let mut previous: Option<f64> = None;
    for (i, x) in samples.iter().enumerate() {
        if x.psi.len() != n || x.psi_dot.len() != n {
            return Err(invalid(
                i,
                format!(
                    "has {} psi and {} psi_dot entries, the log has {n} segments",
                    x.psi.len(),
                    x.psi_dot.len()
                ),
            ));
        }
        if x.sensors.len() > n + 1 {
            return Err(invalid(
                i,
                format!(
                    "has {} sensors, a log of {n} segments has at most {}",
                    x.sensors.len(),
                    n + 1
                ),
            ));
        }
        if x.indicators.len() > n + 1 {
            return Err(invalid(
                i,
                format!(
                    "has {} distortion indicators, a log of {n} segments has at most {}",
                    x.indicators.len(),
                    n + 1
                ),
            ));
        }
        if let Some((s, q)) = x
            .indicators
            .iter()
            .enumerate()
            .find_map(|(s, q)| q.filter(|q| !(q.is_finite() && *q >= 0.0)).map(|q| (s, q)))
        {
            return Err(invalid(
                i,
                format!("sensor {s}: distortion indicator {q} is not finite and ≥ 0"),
            ));
        }
        if !x.t_s.is_finite() {
            return Err(invalid(i, format!("t_s = {} is not finite", x.t_s)));
        }
        if let Some(p) = previous {
            if x.t_s <= p {
                return Err(invalid(
                    i,
                    format!("t_s = {} s is not after the previous sample's {p} s", x.t_s),
                ));
            }
        }
        previous = Some(x.t_s);
        let base = base_values(x);
        if !base.iter().all(admissible) {
            return Err(invalid(
                i,
                format!("base joints {base:?} are not all finite and within ±{MAX_ABS_VALUE:e}"),
            ));
        }
        for (k, (psi, psi_dot)) in x.psi.iter().zip(&x.psi_dot).enumerate() {
            let values = [
                psi.theta_l,
                psi.delta,
                psi_dot.theta_l_dot,
                psi_dot.delta_dot,
            ];
            if !values.iter().all(admissible) {
                return Err(invalid(
                    i,
                    format!(
                        "segment {}: commanded values {values:?} are not all finite and within \
                         ±{MAX_ABS_VALUE:e}",
                        k + 1
                    ),
                ));
            }
        }
        for (s, pose) in x.sensors.iter().enumerate() {
            if let Some(pose) = pose {
                let p = pose.translation.vector;
                let q = pose.rotation;
                let values = [p.x, p.y, p.z, q.w, q.i, q.j, q.k];
                if !values.iter().all(admissible) {
                    return Err(invalid(
                        i,
                        format!(
                            "sensor {s}: pose {values:?} is not all finite and within \
                             ±{MAX_ABS_VALUE:e}"
                        ),
                    ));
                }
                let norm = q.quaternion().norm();
                if (norm - 1.0).abs() > super::log_read::QUATERNION_NORM_TOLERANCE {
                    return Err(invalid(
                        i,
                        format!("sensor {s}: quaternion norm {norm} is not 1"),
                    ));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_stay_short() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            1e-5,
            9.99e-6,
            1e16,
            1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            std::f64::consts::PI,
            123456789.123,
        ] {
            let s = number(v);
            assert!(s.len() < 30, "{v}: {s}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(0.25), "0.25");
    }

    #[test]
    fn empty_slice_writes_header_only() {
        let mut out = Vec::new();
        write_log(&mut out, &[], 1).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "t,theta_l.1,delta.1,theta_l_dot.1,delta_dot.1\n"
        );
    }
}
