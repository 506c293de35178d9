//! The figures of `axode reproduce`, drawn with plotters as SVG and PNG. The only module of
//! axode that imports plotters. Text in PNGs is rasterised from the embedded DejaVu Sans
//! (assets/fonts/, Bitstream Vera licence) through ab_glyph, so no system font library is
//! needed; SVGs carry text as `<text font-family="sans-serif">`.
//!
//! The figures are plain data ([`TimeFigure`], [`AxodeFigure`]) built by `figures/`; this module
//! only draws them: `time.rs` the μ_k(t) panels, `axode.rs` the projected axodes.

mod axode;
mod time;

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

use axode::draw_axode;
use time::draw_time;

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn ensure_font() {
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

pub(crate) fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

pub(super) const GATE_CLOSED: RGBColor = RGBColor(175, 175, 175);
pub(super) const EPSILON: RGBColor = RGBColor(200, 0, 0);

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

/// Draws a figure into a temporary file beside `path` and renames it over `path`, so that an
/// interrupted or failed drawing never leaves a figure that looks whole. The temporary keeps
/// the extension: plotters picks the image format from it.
fn draw_atomic(path: &Path, draw: impl FnOnce(&Path) -> DrawResult) -> Result<(), PlotError> {
    let name = path
        .file_stem()
        .map_or_else(|| "figure".into(), |n| n.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| e.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()));
    let result = draw(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(s));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err(path))
}

/// Writes `dir/stem.svg` and `dir/stem.png`, each whole or not at all.
pub fn write_time_figure(fig: &TimeFigure, dir: &Path, stem: &str) -> Result<Written, PlotError> {
    ensure_font();
    let size = (1400u32, 90 + 330 * fig.panels.len() as u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    draw_atomic(&svg, |tmp| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        draw_time(&root, fig)?;
        root.present().map_err(s)
    })?;
    draw_atomic(&png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        draw_time(&root, fig)?;
        root.present().map_err(s)
    })?;
    Ok(Written { svg, png })
}

/// Writes `dir/stem.svg` and `dir/stem.png`, each whole or not at all.
pub fn write_axode_figure(fig: &AxodeFigure, dir: &Path, stem: &str) -> Result<Written, PlotError> {
    ensure_font();
    let size = (700 * fig.panels.len().max(1) as u32, 860u32);
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    draw_atomic(&svg, |tmp| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        draw_axode(&root, fig)?;
        root.present().map_err(s)
    })?;
    draw_atomic(&png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        draw_axode(&root, fig)?;
        root.present().map_err(s)
    })?;
    Ok(Written { svg, png })
}

pub(super) type DrawResult = Result<(), String>;

/// A plotters error as the message of a [`DrawResult`].
pub(super) fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_is_renamed_into_place_whole_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let fig = TimeFigure {
            title: "t".into(),
            panels: vec![TimePanel {
                title: "p".into(),
                y_desc: "mm".into(),
                traces: Vec::new(),
                threshold: None,
                marks: Vec::new(),
                t_range_s: (0.0, 1.0),
                y_max: 1.0,
                note: None,
            }],
        };
        let w = write_time_figure(&fig, dir.path(), "f").unwrap();
        assert!(w.svg.is_file() && w.png.is_file());
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // A directory in the way: the drawing fails, naming the figure, and leaves nothing.
        let blocked = dir.path().join("g.svg");
        std::fs::create_dir(&blocked).unwrap();
        let e = write_time_figure(&fig, dir.path(), "g").unwrap_err();
        assert!(e.path.ends_with("g.svg"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }
}
