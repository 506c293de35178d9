//! The time panels (Figs 7–11): traces split by gate state, the threshold ε_k, the labelled
//! vertical marks and the note.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{
    palette, s, DrawResult, Mark, MarkKind, TimeFigure, TimePanel, EPSILON, FONT, GATE_CLOSED,
};

pub(super) fn draw_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &TimeFigure,
) -> DrawResult {
    root.fill(&WHITE).map_err(s)?;
    let root = root.titled(&fig.title, (FONT, 30).into_font()).map_err(s)?;
    let panels = root.split_evenly((fig.panels.len().max(1), 1));
    for (panel, area) in fig.panels.iter().zip(&panels) {
        draw_time_panel(area, panel)?;
    }
    Ok(())
}

fn mark_style(kind: MarkKind) -> (RGBColor, &'static str) {
    match kind {
        MarkKind::GateOn | MarkKind::GateOff => (RGBColor(90, 90, 90), "gate"),
        MarkKind::Contact => (RGBColor(0, 130, 0), "contact"),
        MarkKind::WindowStart => (RGBColor(230, 140, 0), "window"),
        MarkKind::Detected => (RGBColor(200, 0, 0), "detected"),
        MarkKind::Tick => (RGBColor(0, 0, 0), "tick"),
    }
}

/// The chart of a time panel: t in s on x, mm on y.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Font size of a mark's label, px; also its width when written upwards.
const LABEL_PX: f64 = 17.0;

fn draw_time_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &TimePanel) -> DrawResult {
    let (t0, t1) = p.t_range_s;
    let y_max = p.y_max;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 24).into_font())
        .margin_left(15)
        .margin_right(25)
        .margin_top(5)
        .x_label_area_size(52)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, 0.0..y_max)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(&p.y_desc)
        .y_label_formatter(&|v: &f64| format!("{v:.0}"))
        .axis_desc_style((FONT, 22).into_font())
        .label_style((FONT, 19).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(s)?;
    draw_traces(&mut chart, p)?;
    if let Some((eps, label)) = &p.threshold {
        let e = *eps;
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t0, e), (t1, e)],
                10,
                6,
                EPSILON.stroke_width(2),
            ))
            .map_err(s)?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 28, y)], EPSILON.stroke_width(2))
            });
    }
    draw_marks(&mut chart, p)?;
    if let Some(note) = &p.note {
        let style = (FONT, 19)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        chart
            .draw_series(std::iter::once(Text::new(
                note.clone(),
                (t0 + 0.015 * (t1 - t0), 0.87 * y_max),
                style,
            )))
            .map_err(s)?;
    }
    if p.traces.iter().any(|t| !t.label.is_empty()) || p.threshold.is_some() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 17).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(s)?;
    }
    Ok(())
}

/// The panel's traces, each split into runs of equal gate state, with their legend entries.
fn draw_traces<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &TimePanel,
) -> DrawResult {
    let y_max = p.y_max;
    let clamp = |v: f64| v.clamp(0.0, y_max);
    let mut legend_done = std::collections::HashSet::new();
    for tr in &p.traces {
        let color = palette(tr.color);
        // Split into runs of equal gate state: closed parts grey, or faint in the trace's
        // colour when several traces overlap.
        let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
        for &(t, v, open) in &tr.points {
            match runs.last_mut() {
                Some((o, pts)) if *o == open => pts.push((t, clamp(v))),
                _ => {
                    // Join the runs: the new run starts at the last point of the previous one.
                    let mut pts = Vec::new();
                    if let Some((_, prev)) = runs.last() {
                        if let Some(&last) = prev.last() {
                            pts.push(last);
                        }
                    }
                    pts.push((t, clamp(v)));
                    runs.push((open, pts));
                }
            }
        }
        let mut labelled = false;
        for (open, pts) in runs {
            let style: ShapeStyle = if open {
                color.stroke_width(2)
            } else if tr.grey_when_closed {
                GATE_CLOSED.stroke_width(2)
            } else {
                color.mix(0.3).stroke_width(1)
            };
            let series = chart.draw_series(LineSeries::new(pts, style)).map_err(s)?;
            if open && !labelled && !tr.label.is_empty() {
                labelled = true;
                let legend = color.stroke_width(3);
                series
                    .label(tr.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], legend));
            } else if !open && tr.grey_when_closed && legend_done.insert("closed") {
                series
                    .label("‖ω‖ ≤ ζ (detection disabled)")
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 28, y)], GATE_CLOSED.stroke_width(3))
                    });
            }
        }
    }
    Ok(())
}

/// Vertical marks with labels written upwards from the bottom beside them, and the ticks at
/// the top. Marks whose lines lie closer than a label's width form a cluster; its labels go
/// left of the cluster's first line, right of its last, then the same higher up.
fn draw_marks<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, p: &TimePanel) -> DrawResult {
    let (t0, t1) = p.t_range_s;
    let y_max = p.y_max;
    let span = t1 - t0;
    let width_px = chart.plotting_area().dim_in_pixel().0.max(1) as f64;
    let px = span / width_px;
    let clusters = clusters(&p.marks, px);
    for m in p.marks.iter().filter(|m| m.kind == MarkKind::Tick) {
        chart
            .draw_series(LineSeries::new(
                vec![(m.t_s, 0.9 * y_max), (m.t_s, y_max)],
                palette(m.color).stroke_width(3),
            ))
            .map_err(s)?;
    }
    for cluster in &clusters {
        let first = cluster[0].t_s;
        let last = cluster[cluster.len() - 1].t_s;
        let mut slot = 0usize;
        for m in cluster {
            let (color, _) = mark_style(m.kind);
            let line = vec![(m.t_s, 0.0), (m.t_s, y_max)];
            match m.kind {
                MarkKind::GateOn | MarkKind::GateOff => chart
                    .draw_series(DashedLineSeries::new(line, 6, 5, color.stroke_width(2)))
                    .map_err(s)?,
                _ => chart
                    .draw_series(LineSeries::new(line, color.stroke_width(2)))
                    .map_err(s)?,
            };
            if m.label.is_empty() {
                continue;
            }
            // A lone mark's label sits right of its line; in a cluster, alternate sides.
            let x = if cluster.len() == 1 || slot % 2 == 1 {
                last + 3.0 * px
            } else {
                first - (4.0 + LABEL_PX) * px
            };
            let tier = if cluster.len() == 1 { 0 } else { slot / 2 };
            slot += 1;
            let y = y_max * (0.03 + 0.34 * tier as f64);
            let style = (FONT, LABEL_PX as u32)
                .into_font()
                .transform(FontTransform::Rotate270)
                .color(&color);
            chart
                .draw_series(std::iter::once(Text::new(m.label.clone(), (x, y), style)))
                .map_err(s)?;
        }
    }
    Ok(())
}

/// The marks other than ticks in time order, grouped where consecutive lines lie closer than
/// a label's width plus a margin (`px`: seconds per pixel).
fn clusters(marks: &[Mark], px: f64) -> Vec<Vec<&Mark>> {
    let mut lines: Vec<&Mark> = marks.iter().filter(|m| m.kind != MarkKind::Tick).collect();
    lines.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut clusters: Vec<Vec<&Mark>> = Vec::new();
    for m in lines {
        match clusters.last_mut() {
            Some(c) if m.t_s - c.last().expect("non-empty").t_s < (LABEL_PX + 8.0) * px => {
                c.push(m)
            }
            _ => clusters.push(vec![m]),
        }
    }
    clusters
}
