//! The axode panels (Fig 4): ISA segments and backbones in 3-D, projected orthographically and
//! clipped to a square view.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{palette, s, AxodeFigure, AxodePanel, DrawResult, FONT};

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

/// The chart of an axode panel: the image plane, mm.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(super) fn draw_axode<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &AxodeFigure,
) -> DrawResult {
    root.fill(&WHITE).map_err(s)?;
    let root = root.titled(&fig.title, (FONT, 26).into_font()).map_err(s)?;
    let areas = root.split_evenly((1, fig.panels.len().max(1)));
    for (panel, area) in fig.panels.iter().zip(&areas) {
        draw_axode_panel(area, panel, fig)?;
    }
    Ok(())
}

/// One panel of `fig`: its lines (faint ones below), the backbones, the frame's axes, then the
/// note and the figure's legend in the top-left corner.
fn draw_axode_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &AxodePanel,
    fig: &AxodeFigure,
) -> DrawResult {
    let (az, el) = (fig.azimuth_deg, fig.elevation_deg);
    let c = project(fig.center_mm, az, el);
    let h = fig.half_width_mm;
    let xr = (c.0 - h, c.0 + h);
    let yr = (c.1 - h, c.1 + h);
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
    draw_frame_axes(&mut chart, az, el)?;
    draw_note_and_legend(&mut chart, panel, fig, (xr.0, yr.1))
}

/// The frame {B_k}'s axes, 10 mm long, projected.
fn draw_frame_axes<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    az: f64,
    el: f64,
) -> DrawResult {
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
    Ok(())
}

/// The panel's note, line by line, then the figure's legend, down from the view's top-left
/// corner `(left, top)` (mm in the image plane).
fn draw_note_and_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &AxodePanel,
    fig: &AxodeFigure,
    (left, top): (f64, f64),
) -> DrawResult {
    let h = fig.half_width_mm;
    let mut y = top - 0.02 * 2.0 * h;
    if let Some(note) = &panel.note {
        for line in note.lines() {
            chart
                .draw_series(std::iter::once(Text::new(
                    line.to_string(),
                    (left + 0.02 * 2.0 * h, y),
                    (FONT, 16).into_font().color(&BLACK),
                )))
                .map_err(s)?;
            y -= 0.045 * h;
        }
    }
    for (color, text) in &fig.legend {
        let col = palette(*color);
        let x = left + 0.02 * 2.0 * h;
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
