//! Colours, sizes and conversions shared by the recording's parts. Rerun takes f32; axode's
//! values are f64 metres, which f32 holds to well under a micrometre at the robot's scale.

use crate::math::{Iso3, Vec3};
use ::rerun::{RecordingStream, TimeCell};

/// The one timeline of a recording.
pub const TIMELINE: &str = "sim_time";

/// RGBA colours.
pub type Rgba = [u8; 4];

/// Segment k's disks, by k (cycling): blue, teal, amber, violet.
const SEGMENT_COLOURS: [Rgba; 4] = [
    [90, 140, 210, 255],
    [70, 180, 150, 255],
    [225, 165, 70, 255],
    [160, 120, 210, 255],
];
pub const BASE_DISK: Rgba = [140, 140, 140, 255];
/// Dark, to stand out on the viewer's light and dark backgrounds alike.
pub const BACKBONE: Rgba = [50, 50, 60, 255];
pub const OBSTACLE: Rgba = [150, 150, 160, 160];
/// The expected (model) axode: green; the sensed one: magenta, as two clearly different hues,
/// the sensed one lighter, since it is noisier and would hide the model's otherwise.
pub const EXPECTED: Rgba = [40, 190, 70, 255];
pub const SENSED: Rgba = [235, 60, 200, 140];
/// Samples with the gate closed (‖ω‖ < ζ): faint grey, as the paper draws them dashed (the
/// viewer draws lines nearly opaque whatever their alpha, so the grey itself is pale).
pub const GATED: Rgba = [205, 205, 205, 70];
pub const CONTACT_TRUTH: Rgba = [255, 40, 40, 255];
pub const ESTIMATE: Rgba = [255, 150, 0, 150];
/// μ_k is drawn in its segment's colour; ε_k in grey.
pub const EPSILON: Rgba = [200, 200, 200, 255];
pub const GATED_SERIES: Rgba = [150, 150, 150, 120];

/// Method i's score in the methods view, by the order of `--method` (cycling): blue, orange,
/// green, violet, red, brown; its threshold is the same hue, paler and thinner.
const METHOD_COLOURS: [Rgba; 6] = [
    [70, 130, 220, 255],
    [235, 130, 40, 255],
    [50, 170, 80, 255],
    [150, 90, 210, 255],
    [215, 60, 60, 255],
    [150, 110, 70, 255],
];
pub const METHOD_SCORE_WIDTH: f32 = 1.5;
pub const METHOD_THRESHOLD_WIDTH: f32 = 1.0;

pub fn method_colour(index: usize) -> Rgba {
    METHOD_COLOURS[index % METHOD_COLOURS.len()]
}

/// Method i's colour halfway to white.
pub fn method_threshold_colour(index: usize) -> Rgba {
    let [r, g, b, _] = method_colour(index);
    let pale = |c: u8| c + (255 - c) / 2;
    [pale(r), pale(g), pale(b), 255]
}

/// Thickness of an axode line, m.
pub const AXODE_RADIUS_M: f32 = 1.5e-4;
pub const BACKBONE_RADIUS_M: f32 = 2.5e-4;
pub const CONTACT_RADIUS_M: f32 = 8e-4;
/// Length of each drawn sensor axis, m.
pub const SENSOR_AXIS_M: f32 = 0.006;

pub fn segment_colour(k: usize) -> Rgba {
    SEGMENT_COLOURS[(k.max(1) - 1) % SEGMENT_COLOURS.len()]
}

pub fn v3(v: &Vec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A pose as Rerun's translation and quaternion (x, y, z, w).
pub fn pose_parts(p: &Iso3) -> ([f32; 3], ::rerun::Quaternion) {
    let q = p.rotation.quaternion();
    (
        v3(&p.translation.vector),
        ::rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
    )
}

/// Sets the stream's `sim_time` for what is logged next (nanoseconds, so that negative log
/// times are kept rather than refused).
pub fn set_time(rec: &RecordingStream, t_s: f64) {
    if t_s.is_finite() {
        rec.set_time(
            TIMELINE,
            TimeCell::from_duration_nanos((t_s * 1e9).round() as i64),
        );
    }
}
