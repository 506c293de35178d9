//! The figures of `axode reproduce`, drawn with plotters as SVG and PNG. The only file of axode
//! that imports plotters. Text in PNGs is rasterised from the embedded DejaVu Sans
//! (assets/fonts/, Bitstream Vera licence) through ab_glyph, so no system font library is
//! needed; SVGs carry text as `<text font-family="sans-serif">`.
//!
//! The figures are plain data ([`TimeFigure`], [`AxodeFigure`]) built by `figures.rs`; this file
//! only draws them.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn ensure_font() {
    REGISTER.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_err() {
            panic!("the embedded DejaVu Sans is a valid TrueType font");
        }
    });
}

/// Categorical colours (Okabe–Ito, readable by colour-blind readers), then greys.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 60, 20),
    RGBColor(100, 100, 100),
    RGBColor(150, 150, 0),
    RGBColor(0, 0, 0),
];

fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

const GATE_CLOSED: RGBColor = RGBColor(175, 175, 175);
const EPSILON: RGBColor = RGBColor(200, 0, 0);

/// One curve of a time panel: (t s, value, gate open).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub label: String,
    /// Index into the palette.
    pub color: usize,
    pub points: Vec<(f64, f64, bool)>,
    /// Draw the gate-closed parts in grey (true for single-trial figures).
    pub grey_when_closed: bool,
}

/// What a vertical line marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkKind {
    /// ‖ω‖ rose above ζ ("detection enabled").
    GateOn,
    /// ‖ω‖ fell to ζ ("detection disabled").
    GateOff,
    /// The segment's first true contact (simulator ground truth).
    Contact,
    /// First over-threshold estimate of the detection window (t_c).
    WindowStart,
    /// The detection (t_f).
    Detected,
    /// A short tick at the top of the panel (Fig 11's per-trial detections).
    Tick,
}

/// A vertical line with a label.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub t_s: f64,
    pub kind: MarkKind,
    pub label: String,
    /// Palette index for ticks.
    pub color: usize,
}

/// One panel: time on x, a quantity in mm on y.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePanel {
    pub title: String,
    pub y_desc: String,
    pub traces: Vec<Trace>,
    /// The threshold line (ε_k, mm) and its label.
    pub threshold: Option<(f64, String)>,
    pub marks: Vec<Mark>,
    pub t_range_s: (f64, f64),
    /// Values above are drawn at the top edge.
    pub y_max: f64,
    /// Text printed inside the panel's top-left corner.
    pub note: Option<String>,
}

/// Stacked time panels.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeFigure {
    pub title: String,
    pub panels: Vec<TimePanel>,
}

/// A line segment in 3-D, mm, with its style.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line3 {
    pub a: [f64; 3],
    pub b: [f64; 3],
    /// Palette index.
    pub color: usize,
    /// Drawn thin and light (an ISA with ‖ω‖ ≤ ζ: the paper's dashed ones).
    pub faint: bool,
}

/// One panel of Fig 4: lines and polylines in 3-D, projected.
#[derive(Debug, Clone, PartialEq)]
pub struct AxodePanel {
    pub title: String,
    pub lines: Vec<Line3>,
    /// Polylines drawn black (the segment's backbone at a few instants).
    pub polylines: Vec<Vec<[f64; 3]>>,
    pub note: Option<String>,
}

/// Side-by-side axode panels sharing one projection and one scale.
#[derive(Debug, Clone, PartialEq)]
pub struct AxodeFigure {
    pub title: String,
    pub panels: Vec<AxodePanel>,
    /// View direction: azimuth about z and elevation above the xy plane, degrees.
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    /// Half-width of the square view around its centre, mm.
    pub half_width_mm: f64,
    pub center_mm: [f64; 3],
    /// Legend entries (palette index, text).
    pub legend: Vec<(usize, String)>,
}

/// The files a figure was written to.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub svg: PathBuf,
    pub png: PathBuf,
}

fn err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `dir/stem.svg` and `dir/stem.png`.
pub fn write_time_figure(fig: &TimeFigure, dir: &Path, stem: &str) -> Result<Written, PlotError> {
    ensure_font();
    let size = (1400u32, 90 + 330 * fig.panels.len() as u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_time(&root, fig).map_err(err(&svg))?;
        root.present().map_err(err(&svg))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_time(&root, fig).map_err(err(&png))?;
        root.present().map_err(err(&png))?;
    }
    Ok(Written { svg, png })
}

/// Writes `dir/stem.svg` and `dir/stem.png`.
pub fn write_axode_figure(fig: &AxodeFigure, dir: &Path, stem: &str) -> Result<Written, PlotError> {
    ensure_font();
    let size = (700 * fig.panels.len().max(1) as u32, 860u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_axode(&root, fig).map_err(err(&svg))?;
        root.present().map_err(err(&svg))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_axode(&root, fig).map_err(err(&png))?;
        root.present().map_err(err(&png))?;
    }
    Ok(Written { svg, png })
}

type DrawResult = Result<(), String>;

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn draw_time<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &TimeFigure) -> DrawResult {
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
    // Vertical marks with labels written upwards from the bottom beside them. Marks whose
    // lines lie closer than a label's width form a cluster; its labels go left of the
    // cluster's first line, right of its last, then the same higher up.
    let span = t1 - t0;
    let width_px = chart.plotting_area().dim_in_pixel().0.max(1) as f64;
    let px = span / width_px;
    const LABEL_PX: f64 = 17.0;
    let mut lines: Vec<&Mark> = p
        .marks
        .iter()
        .filter(|m| m.kind != MarkKind::Tick)
        .collect();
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
    if let Some(note) = &p.note {
        let style = (FONT, 19)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        chart
            .draw_series(std::iter::once(Text::new(
                note.clone(),
                (t0 + 0.015 * span, 0.87 * y_max),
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

/// Orthographic projection onto the image plane of a camera at `azimuth` about z and
/// `elevation` above the xy plane: (right, up) in mm.
pub fn project(p: [f64; 3], azimuth_deg: f64, elevation_deg: f64) -> (f64, f64) {
    let (sa, ca) = azimuth_deg.to_radians().sin_cos();
    let (se, ce) = elevation_deg.to_radians().sin_cos();
    let right = -sa * p[0] + ca * p[1];
    let up = -se * (ca * p[0] + sa * p[1]) + ce * p[2];
    (right, up)
}

/// Liang–Barsky: the part of segment a→b inside the box, if any.
fn clip(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t.0 = t.0.max(r);
            } else {
                t.1 = t.1.min(r);
            }
        }
    }
    (t.0 <= t.1).then_some((
        (a.0 + t.0 * dx, a.1 + t.0 * dy),
        (a.0 + t.1 * dx, a.1 + t.1 * dy),
    ))
}

fn draw_axode<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &AxodeFigure) -> DrawResult {
    root.fill(&WHITE).map_err(s)?;
    let root = root.titled(&fig.title, (FONT, 26).into_font()).map_err(s)?;
    let (az, el) = (fig.azimuth_deg, fig.elevation_deg);
    let c = project(fig.center_mm, az, el);
    let h = fig.half_width_mm;
    let xr = (c.0 - h, c.0 + h);
    let yr = (c.1 - h, c.1 + h);
    let areas = root.split_evenly((1, fig.panels.len().max(1)));
    for (panel, area) in fig.panels.iter().zip(&areas) {
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT, 22).into_font())
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("image plane, right [mm]")
            .y_desc("image plane, up [mm]")
            .x_label_formatter(&|v: &f64| format!("{v:.0}"))
            .y_label_formatter(&|v: &f64| format!("{v:.0}"))
            .axis_desc_style((FONT, 19).into_font())
            .label_style((FONT, 17).into_font())
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()
            .map_err(s)?;
        // Faint (gate-closed) lines first, so that the gated axode sits on top.
        for faint in [true, false] {
            for l in panel.lines.iter().filter(|l| l.faint == faint) {
                let (a, b) = (project(l.a, az, el), project(l.b, az, el));
                let Some((a, b)) = clip(a, b, xr, yr) else {
                    continue;
                };
                let style = if faint {
                    palette(l.color).mix(0.35).stroke_width(1)
                } else {
                    palette(l.color).mix(0.8).stroke_width(1)
                };
                chart
                    .draw_series(LineSeries::new(vec![a, b], style))
                    .map_err(s)?;
            }
        }
        for poly in &panel.polylines {
            let pts: Vec<(f64, f64)> = poly.iter().map(|p| project(*p, az, el)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), BLACK.stroke_width(3)))
                .map_err(s)?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))
                .map_err(s)?;
        }
        // The frame {B_k}'s axes, 10 mm long.
        for (i, (axis, name)) in [
            ([10.0, 0.0, 0.0], "x"),
            ([0.0, 10.0, 0.0], "y"),
            ([0.0, 0.0, 10.0], "z"),
        ]
        .into_iter()
        .enumerate()
        {
            let col = [
                RGBColor(200, 0, 0),
                RGBColor(0, 150, 0),
                RGBColor(0, 0, 200),
            ][i];
            let (o, e) = (project([0.0; 3], az, el), project(axis, az, el));
            chart
                .draw_series(LineSeries::new(vec![o, e], col.stroke_width(3)))
                .map_err(s)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.to_string(),
                    e,
                    (FONT, 18).into_font().color(&col),
                )))
                .map_err(s)?;
        }
        let mut y = yr.1 - 0.02 * 2.0 * h;
        if let Some(note) = &panel.note {
            for line in note.lines() {
                chart
                    .draw_series(std::iter::once(Text::new(
                        line.to_string(),
                        (xr.0 + 0.02 * 2.0 * h, y),
                        (FONT, 16).into_font().color(&BLACK),
                    )))
                    .map_err(s)?;
                y -= 0.045 * h;
            }
        }
        for (color, text) in &fig.legend {
            let col = palette(*color);
            let x = xr.0 + 0.02 * 2.0 * h;
            chart
                .draw_series(LineSeries::new(
                    vec![(x, y - 0.015 * h), (x + 0.08 * h, y - 0.015 * h)],
                    col.stroke_width(3),
                ))
                .map_err(s)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    text.clone(),
                    (x + 0.1 * h, y),
                    (FONT, 16).into_font().color(&BLACK),
                )))
                .map_err(s)?;
            y -= 0.045 * h;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside_part_and_drops_the_outside() {
        let b = ((0.0, 1.0), (0.0, 1.0));
        assert_eq!(
            clip((-1.0, 0.5), (2.0, 0.5), b.0, b.1),
            Some(((0.0, 0.5), (1.0, 0.5)))
        );
        assert_eq!(clip((2.0, 2.0), (3.0, 3.0), b.0, b.1), None);
        let inside = ((0.2, 0.2), (0.4, 0.6));
        assert_eq!(clip(inside.0, inside.1, b.0, b.1), Some(inside));
    }

    #[test]
    fn the_projection_looks_along_its_axis() {
        // From azimuth 0, elevation 0 the camera looks along −x: y is right, z is up.
        let (r, u) = project([5.0, 2.0, 3.0], 0.0, 0.0);
        assert!((r - 2.0).abs() < 1e-12 && (u - 3.0).abs() < 1e-12);
        // From straight above (elevation 90°), z vanishes.
        let (_, u) = project([0.0, 0.0, 7.0], 30.0, 90.0);
        assert!(u.abs() < 1e-12);
    }
}
