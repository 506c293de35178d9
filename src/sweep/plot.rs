//! The sweep's pictures (plotters, SVG and PNG): latency distributions per method
//! configuration, and ROC curves from threshold lists.
//!
//! Both figures are 1000 × 600 px, text in the embedded DejaVu Sans (see
//! `crate::reproduce::plot`), and written whole: the SVG is drawn in memory and written through
//! [`crate::results::write_atomic`], the PNG to a temporary file beside it that is renamed into
//! place. Nothing random goes in, so the same input gives the same bytes.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::summary::detection_latency;
use super::{Summary, SweepError, TrialRow};
use crate::reproduce::plot::{ensure_font, palette, FONT};

/// The files [`write_plots`] wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotFiles {
    pub files: Vec<PathBuf>,
}

/// Width and height of both figures, px.
const SIZE: (u32, u32) = (1000, 600);

/// Writes `latency.svg`/`.png` and `roc.svg`/`.png` into `dir` (which must exist), in that
/// order. `threshold_param(method)` names the parameter of a method that is its detection
/// threshold (the ROC's swept variable).
///
/// * latency: one column per configuration of `summary` (its order), each real detection's
///   latency (touched, detected, with a latency) a dot spread sideways by its index in the
///   column, a box from the lower to the upper quartile and the median as a thick line
///   (quantile p is `sorted[min(⌊p n⌋, n − 1)]`, so the median is the summary's upper median);
///   a configuration without latencies shows "none".
/// * roc: detection rate (left) and median latency (right) against false alarms per hour. The
///   configurations of one method whose params differ only in the threshold parameter are one
///   curve, ordered by the threshold's value and labelled with it; the others are single
///   points labelled with the configuration's label. Configurations without a per-hour rate
///   (no monitored motion) are left out, and a point without a rate or a median leaves that
///   panel.
///
/// # Errors
/// [`SweepError::Plot`] if a figure cannot be drawn, [`SweepError::Io`] if it cannot be
/// written.
pub fn write_plots(
    dir: &Path,
    rows: &[TrialRow],
    summary: &Summary,
    threshold_param: &dyn Fn(&str) -> Option<&'static str>,
) -> Result<PlotFiles, SweepError> {
    ensure_font();
    let columns = latency_columns(rows, summary);
    let roc = roc_series(summary, threshold_param);
    let mut files = Vec::new();
    write_figure(dir, "latency", &Figure::Latency(&columns), &mut files)?;
    write_figure(dir, "roc", &Figure::Roc(&roc), &mut files)?;
    Ok(PlotFiles { files })
}

/// A figure as plain data, drawn on either backend.
enum Figure<'a> {
    Latency(&'a [Column]),
    Roc(&'a [RocSeries]),
}

impl Figure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        match self {
            Figure::Latency(columns) => draw_latency(root, columns),
            Figure::Roc(series) => draw_roc(root, series),
        }
    }
}

fn write_figure(
    dir: &Path,
    stem: &str,
    fig: &Figure<'_>,
    files: &mut Vec<PathBuf>,
) -> Result<(), SweepError> {
    let plot_err = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| SweepError::Plot { path, message }
    };

    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        fig.draw(&root).map_err(plot_err(&svg))?;
        root.present().map_err(|e| plot_err(&svg)(e.to_string()))?;
    }
    crate::results::write_atomic(&svg, text.as_bytes()).map_err(|e| SweepError::Io {
        path: svg.clone(),
        source: e.into_io(),
    })?;
    files.push(svg);

    let png = dir.join(format!("{stem}.png"));
    // plotters picks the image format from the extension, so the temporary ends in `.png`.
    let tmp = dir.join(format!(".{stem}.tmp-{}.png", std::process::id()));
    let drawn = (|| {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(|e| e.to_string())
    })();
    if let Err(message) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(SweepError::Plot { path: png, message });
    }
    if let Err(source) = std::fs::rename(&tmp, &png) {
        let _ = std::fs::remove_file(&tmp);
        return Err(SweepError::Io { path: png, source });
    }
    files.push(png);
    Ok(())
}

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// 1, 2, 2.5 or 5 × 10^k at or above `v` (1 for `v` ≤ 0 or not finite).
fn nice_ceil(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 1.0;
    }
    let scale = 10f64.powf(v.log10().floor());
    let m = v / scale;
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .find(|&c| m <= c * (1.0 + 1e-12))
        .unwrap_or(10.0);
    step * scale
}

// ---------------------------------------------------------------------------------------------
// Latency per configuration

/// One configuration's column: its label and its detections' latencies in row order.
struct Column {
    label: String,
    latencies: Vec<f64>,
}

fn latency_columns(rows: &[TrialRow], summary: &Summary) -> Vec<Column> {
    summary
        .configs
        .iter()
        .map(|c| Column {
            label: c.label.clone(),
            latencies: rows
                .iter()
                .filter(|r| r.method == c.method && r.params == c.params)
                .filter_map(detection_latency)
                .collect(),
        })
        .collect()
}

/// `sorted[min(⌊p n⌋, n − 1)]` of a sorted, non-empty slice.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let i = ((p * sorted.len() as f64).floor() as usize).min(sorted.len() - 1);
    sorted[i]
}

/// Sideways offset of the k-th dot of a column, in column widths (−0.25..0.25): the golden
/// ratio sequence, which spreads any number of dots evenly without randomness.
fn spread(k: usize) -> f64 {
    ((k as f64 * 0.618_033_988_749_895).fract() - 0.5) * 0.5
}

/// Axis labels of the columns: lines (the method, then one per parameter) and one font size
/// for all, the largest from 16 px down to 10 px at which every line fits its column; lines
/// still too wide at 10 px are shortened with "…".
fn column_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    columns: &[Column],
    column_px: f64,
) -> Result<(Vec<Vec<String>>, u32), String> {
    let lines: Vec<Vec<String>> = columns
        .iter()
        .map(|c| match c.label.split_once(':') {
            None => vec![c.label.clone()],
            Some((m, p)) => std::iter::once(m.to_owned())
                .chain(p.split(',').map(str::to_owned))
                .collect(),
        })
        .collect();
    let room = (column_px - 6.0).max(10.0);
    let width = |text: &str, px: u32| -> Result<f64, String> {
        let style: TextStyle = (FONT, px).into_font().into();
        Ok(f64::from(
            root.estimate_text_size(text, &style).map_err(s)?.0,
        ))
    };
    let mut size = 10;
    for px in (10..=16).rev() {
        let mut fits = true;
        for l in lines.iter().flatten() {
            if width(l, px)? > room {
                fits = false;
                break;
            }
        }
        if fits {
            size = px;
            break;
        }
    }
    let mut out = Vec::with_capacity(lines.len());
    for col in lines {
        let mut fitted = Vec::with_capacity(col.len());
        for l in col {
            let mut l = l;
            while width(&l, size)? > room && l.chars().count() > 1 {
                let mut chars: Vec<char> = l.chars().collect();
                if chars.last() == Some(&'…') {
                    chars.pop();
                }
                chars.pop();
                chars.push('…');
                l = chars.into_iter().collect();
            }
            fitted.push(l);
        }
        out.push(fitted);
    }
    Ok((out, size))
}

fn draw_latency<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    columns: &[Column],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(s)?;
    let area = root
        .titled("Detection latency per method", (FONT, 26).into_font())
        .map_err(s)?;
    let n = columns.len().max(1);
    let (y_label_px, margin_px) = (80u32, 20u32);
    let column_px = f64::from(SIZE.0 - y_label_px - 2 * margin_px) / n as f64;
    let (labels, label_px) = column_labels(root, columns, column_px)?;
    let max_lines = labels.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let line_px = label_px + 3;

    let y_max = nice_ceil(
        columns
            .iter()
            .flat_map(|c| c.latencies.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            * 1.1,
    );
    let mut chart = ChartBuilder::on(&area)
        .margin(margin_px)
        .x_label_area_size(max_lines * line_px + 14)
        .y_label_area_size(y_label_px)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..y_max)
        .map_err(s)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("latency [s]")
        .axis_desc_style((FONT, 20).into_font())
        .label_style((FONT, 16).into_font())
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(s)?;

    for (i, c) in columns.iter().enumerate() {
        let x = i as f64;
        let color = palette(i);
        if c.latencies.is_empty() {
            let style = (FONT, 16)
                .into_font()
                .color(&RGBColor(110, 110, 110))
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            chart
                .draw_series(std::iter::once(Text::new(
                    "none".to_owned(),
                    (x, 0.03 * y_max),
                    style,
                )))
                .map_err(s)?;
            continue;
        }
        let mut sorted = c.latencies.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| quantile(&sorted, p).min(y_max);
        let (q1, med, q3) = (q(0.25), q(0.5), q(0.75));
        let (x0, x1) = (x - 0.3, x + 0.3);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, q1), (x1, q3)],
                color.mix(0.15).filled(),
            )))
            .map_err(s)?;
        chart
            .draw_series(c.latencies.iter().enumerate().map(|(k, &v)| {
                Circle::new((x + spread(k), v.min(y_max)), 3, color.mix(0.7).filled())
            }))
            .map_err(s)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, q1), (x1, q3)],
                color.stroke_width(2),
            )))
            .map_err(s)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, med), (x1, med)],
                BLACK.stroke_width(3),
            )))
            .map_err(s)?;
    }

    // The category labels, under the axis (drawn on the whole figure, in its pixels).
    for (i, lines) in labels.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64, 0.0));
        for (j, line) in lines.iter().enumerate() {
            let style = (FONT, label_px)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            root.draw(&Text::new(
                line.clone(),
                (px, py + 8 + (j as u32 * line_px) as i32),
                style,
            ))
            .map_err(s)?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// ROC

/// One configuration as a point of the ROC panels.
struct RocPoint {
    per_hour: f64,
    rate: Option<f64>,
    median_s: Option<f64>,
    /// Written beside the point: the threshold's value on a curve, the label of a single point.
    text: String,
}

/// A curve (configurations differing only in their threshold) or a single point.
struct RocSeries {
    label: String,
    points: Vec<RocPoint>,
    curve: bool,
}

/// A configuration's threshold: its method, its other params, the threshold's key and value.
struct Threshold {
    method: String,
    others: String,
    key: &'static str,
    value: String,
}

/// The threshold of a configuration whose method has a threshold parameter that its params
/// (`key=value,key=value`) set.
fn threshold_of(
    method: &str,
    params: &str,
    threshold_param: &dyn Fn(&str) -> Option<&'static str>,
) -> Option<Threshold> {
    let key = threshold_param(method)?;
    let mut value = None;
    let mut others = Vec::new();
    for item in params.split(',').filter(|p| !p.is_empty()) {
        match item.split_once('=') {
            Some((k, v)) if k.trim() == key && value.is_none() => value = Some(v.trim().to_owned()),
            _ => others.push(item),
        }
    }
    Some(Threshold {
        method: method.to_owned(),
        others: others.join(","),
        key,
        value: value?,
    })
}

/// A group of configurations differing only in their threshold, or a configuration without
/// one.
enum Entry {
    Group {
        /// Method, other params, threshold key.
        id: (String, String, &'static str),
        points: Vec<(String, RocPoint)>,
        label: String,
    },
    Single(RocSeries),
}

/// By the threshold's value; values that are not numbers after, by their text.
fn threshold_order(a: &str, b: &str) -> std::cmp::Ordering {
    use std::cmp::Ordering::{Greater, Less};
    match (a.parse::<f64>().ok(), b.parse::<f64>().ok()) {
        (Some(x), Some(y)) => x.total_cmp(&y).then_with(|| a.cmp(b)),
        (Some(_), None) => Less,
        (None, Some(_)) => Greater,
        (None, None) => a.cmp(b),
    }
}

/// The ROC series of `summary`, in order of their first configuration.
fn roc_series(
    summary: &Summary,
    threshold_param: &dyn Fn(&str) -> Option<&'static str>,
) -> Vec<RocSeries> {
    let mut entries: Vec<Entry> = Vec::new();
    for c in &summary.configs {
        let Some(per_hour) = c.figures.false_alarms.per_hour else {
            continue;
        };
        let point = |text: String| RocPoint {
            per_hour,
            rate: c.figures.detection_rate,
            median_s: c.figures.latency.median_s,
            text,
        };
        let Some(t) = threshold_of(&c.method, &c.params, threshold_param) else {
            entries.push(Entry::Single(RocSeries {
                label: c.label.clone(),
                points: vec![point(c.label.clone())],
                curve: false,
            }));
            continue;
        };
        let id = (t.method, t.others, t.key);
        let found = entries.iter_mut().find_map(|e| match e {
            Entry::Group { id: g, points, .. } if *g == id => Some(points),
            _ => None,
        });
        match found {
            Some(points) => points.push((t.value.clone(), point(t.value))),
            None => entries.push(Entry::Group {
                id,
                points: vec![(t.value.clone(), point(t.value))],
                label: c.label.clone(),
            }),
        }
    }
    entries
        .into_iter()
        .map(|e| match e {
            Entry::Single(s) => s,
            Entry::Group {
                mut points, label, ..
            } if points.len() == 1 => {
                let (_, mut p) = points.pop().expect("one point");
                p.text.clone_from(&label);
                RocSeries {
                    label,
                    points: vec![p],
                    curve: false,
                }
            }
            Entry::Group {
                id: (method, others, key),
                mut points,
                ..
            } => {
                points.sort_by(|(a, _), (b, _)| threshold_order(a, b));
                let base = if others.is_empty() {
                    method
                } else {
                    format!("{method}:{others}")
                };
                RocSeries {
                    label: format!("{base} by {key}"),
                    points: points.into_iter().map(|(_, p)| p).collect(),
                    curve: true,
                }
            }
        })
        .collect()
}

fn draw_roc<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[RocSeries],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(s)?;
    let area = root
        .titled(
            "Detection and latency against false alarms",
            (FONT, 26).into_font(),
        )
        .map_err(s)?;
    let panels = area.split_evenly((1, 2));
    let all = || series.iter().flat_map(|r| r.points.iter());
    let x_max = nice_ceil(all().map(|p| p.per_hour).fold(0.0, f64::max) * 1.1);
    let latency_max = nice_ceil(all().filter_map(|p| p.median_s).fold(0.0, f64::max) * 1.15);
    draw_roc_panel(
        &panels[0],
        series,
        x_max,
        1.05,
        "detection rate",
        true,
        |p| p.rate,
    )?;
    draw_roc_panel(
        &panels[1],
        series,
        x_max,
        latency_max,
        "median latency [s]",
        false,
        |p| p.median_s,
    )?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn draw_roc_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[RocSeries],
    x_max: f64,
    y_max: f64,
    y_desc: &str,
    legend: bool,
    y: impl Fn(&RocPoint) -> Option<f64>,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d(0.0..x_max, 0.0..y_max)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("false alarms per hour of monitored motion (linear)")
        .y_desc(y_desc)
        .axis_desc_style((FONT, 16).into_font())
        .label_style((FONT, 14).into_font())
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(s)?;
    let text_style = |color: RGBColor| {
        (FONT, 13)
            .into_font()
            .color(&color)
            .pos(Pos::new(HPos::Left, VPos::Bottom))
    };
    for (i, r) in series.iter().enumerate() {
        let color = palette(i);
        let pts: Vec<(f64, f64, &str)> = r
            .points
            .iter()
            .filter_map(|p| y(p).map(|v| (p.per_hour, v, p.text.as_str())))
            .filter(|(x, v, _)| x.is_finite() && v.is_finite())
            .collect();
        if r.curve {
            let anno = chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|&(x, v, _)| (x, v)),
                    color.stroke_width(2),
                ))
                .map_err(s)?;
            if legend {
                anno.label(r.label.clone()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (24, 0)], color.stroke_width(2))
                        + Circle::new((12, 0), 4, color.filled())
                });
            }
            chart
                .draw_series(pts.iter().map(|&(x, v, t)| {
                    EmptyElement::at((x, v))
                        + Circle::new((0, 0), 4, color.filled())
                        + Text::new(t.to_owned(), (5, -4), text_style(color))
                }))
                .map_err(s)?;
        } else {
            let anno = chart
                .draw_series(pts.iter().map(|&(x, v, t)| {
                    EmptyElement::at((x, v))
                        + TriangleMarker::new((0, 0), 7, color.filled())
                        + Text::new(t.to_owned(), (7, -5), text_style(color))
                }))
                .map_err(s)?;
            if legend {
                anno.label(r.label.clone())
                    .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 7, color.filled()));
            }
        }
    }
    if legend && !series.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FONT, 13).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(s)?;
    }
    if series.is_empty() {
        let style = (FONT, 16)
            .into_font()
            .color(&RGBColor(110, 110, 110))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(
                "no configuration with monitored motion".to_owned(),
                (x_max / 2.0, y_max / 2.0),
                style,
            )))
            .map_err(s)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::rows::test_row;
    use super::*;

    fn threshold(method: &str) -> Option<&'static str> {
        match method {
            "paper" => Some("epsilon_mm"),
            "other" => Some("k"),
            _ => None,
        }
    }

    fn configs() -> Vec<(String, String)> {
        [
            ("paper", "epsilon_mm=16,q_s=0.2"),
            ("paper", "epsilon_mm=4,q_s=0.2"),
            ("paper", "epsilon_mm=8,q_s=0.2"),
            ("norm", ""),
            ("other", "q_s=0.2"),
            ("silent", "x=1"),
        ]
        .iter()
        .map(|(m, p)| ((*m).to_owned(), (*p).to_owned()))
        .collect()
    }

    /// Ten trials per configuration but the last: touched segments detected after a latency
    /// that grows with the threshold, and a free segment with false alarms that fall with it.
    fn rows() -> Vec<TrialRow> {
        let mut rows = Vec::new();
        for (c, (method, params)) in configs().iter().enumerate().take(5) {
            for trial in 0..10 {
                let mut hit = test_row(trial, method, params);
                hit.touched = true;
                hit.detected = trial % 4 != c % 4;
                hit.latency_s = hit
                    .detected
                    .then(|| 0.05 * (c + 1) as f64 + 0.01 * trial as f64);
                hit.monitored_motion_s = 30.0;
                rows.push(hit);
                let mut free = test_row(trial, method, params);
                free.segment = 2;
                free.false_alarm = trial < 5 - c.min(4);
                free.detected = free.false_alarm;
                free.monitored_motion_s = 60.0;
                rows.push(free);
            }
        }
        rows
    }

    #[test]
    fn the_plots_are_written_decodable_labelled_and_repeatable() {
        let rows = rows();
        let summary = Summary::of(&rows, &configs());
        let dir = tempfile::tempdir().unwrap();
        let files = write_plots(dir.path(), &rows, &summary, &threshold).unwrap();
        let names: Vec<String> = files
            .files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["latency.svg", "latency.png", "roc.svg", "roc.png"]);
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            4,
            "no temporary"
        );
        for png in [&files.files[1], &files.files[3]] {
            let decoder = png::Decoder::new(std::fs::File::open(png).unwrap());
            let mut reader = decoder.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.width, info.height), (1000, 600), "{}", png.display());
        }
        let latency = std::fs::read_to_string(&files.files[0]).unwrap();
        for label in [
            "Detection latency per method",
            "epsilon_mm=16",
            "q_s=0.2",
            "norm",
            "none",
        ] {
            assert!(latency.contains(label), "latency.svg lacks {label}");
        }
        let roc = std::fs::read_to_string(&files.files[2]).unwrap();
        for label in [
            "paper:q_s=0.2 by epsilon_mm",
            "other:q_s=0.2",
            "norm",
            "false alarms per hour",
        ] {
            assert!(roc.contains(label), "roc.svg lacks {label}");
        }
        assert!(!roc.contains("silent"), "no monitored motion: left out");

        let again = tempfile::tempdir().unwrap();
        let second = write_plots(again.path(), &rows, &summary, &threshold).unwrap();
        for (a, b) in files.files.iter().zip(&second.files) {
            assert_eq!(
                std::fs::read(a).unwrap(),
                std::fs::read(b).unwrap(),
                "{}",
                a.display()
            );
        }
    }

    #[test]
    fn a_threshold_list_is_one_curve_ordered_by_value() {
        let rows = rows();
        let summary = Summary::of(&rows, &configs());
        let series = roc_series(&summary, &threshold);
        let labels: Vec<&str> = series.iter().map(|r| r.label.as_str()).collect();
        assert_eq!(
            labels,
            ["paper:q_s=0.2 by epsilon_mm", "norm", "other:q_s=0.2"]
        );
        let texts: Vec<&str> = series[0].points.iter().map(|p| p.text.as_str()).collect();
        assert_eq!(texts, ["4", "8", "16"]);
        assert!(series[0].curve && !series[1].curve && !series[2].curve);
        // Alone in its group: a single point with the configuration's label.
        let one = Summary::of(&rows, &configs()[2..3]);
        let series = roc_series(&one, &threshold);
        assert_eq!(series.len(), 1);
        assert!(!series[0].curve);
        assert_eq!(series[0].points[0].text, "paper:epsilon_mm=8,q_s=0.2");
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_file() {
        let rows = rows();
        let summary = Summary::of(&rows, &configs());
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such");
        let msg = write_plots(&missing, &rows, &summary, &threshold)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("latency.svg"), "{msg}");
    }

    #[test]
    fn long_labels_shrink_then_are_shortened_to_fit_their_column() {
        ensure_font();
        let columns: Vec<Column> = (0..30)
            .map(|i| Column {
                label: format!("averyverylongmethodname{i}:some_parameter=123456,q_s=0.2"),
                latencies: Vec::new(),
            })
            .collect();
        let mut text = String::new();
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        let (labels, px) = column_labels(&root, &columns, 30.0).unwrap();
        assert_eq!(px, 10);
        assert_eq!(labels[0].len(), 3);
        let style: TextStyle = (FONT, px).into_font().into();
        for l in labels.iter().flatten() {
            assert!(l.ends_with('…'), "{l}");
            assert!(root.estimate_text_size(l, &style).unwrap().0 <= 24, "{l}");
        }
        let short = [Column {
            label: "norm".into(),
            latencies: Vec::new(),
        }];
        assert_eq!(
            column_labels(&root, &short, 300.0).unwrap(),
            (vec![vec!["norm".to_owned()]], 16)
        );
    }

    #[test]
    fn nice_limits_and_quantiles() {
        assert_eq!(nice_ceil(0.0), 1.0);
        assert_eq!(nice_ceil(0.37), 0.5);
        assert_eq!(nice_ceil(1.0), 1.0);
        assert_eq!(nice_ceil(2.2), 2.5);
        assert_eq!(nice_ceil(7.0), 10.0);
        assert_eq!(nice_ceil(130.0), 200.0);
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(
            (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75)),
            (2.0, 3.0, 4.0)
        );
        assert!((0..1000).all(|k| spread(k).abs() <= 0.25));
    }
}
