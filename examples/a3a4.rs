//! Measures assumptions A3 and A4 on the simulated robot: a rod stops disk J of segment K while
//! that segment bends straight → 45° (δ = 0) in 3 s from 0.5 s, the others commanded straight;
//! the rod is placed where disk J is at 2.0 s. Each case is a scene run with the library's
//! measurement (`axode::reproduce::measure_scenario`, the definitions of docs/reproduce.md's
//! A3/A4 table: against the same scene run without the rod), at the segment's detection and at
//! the end of the motion (3.5 s).
//! `cargo run --release --example a3a4 [DT_S]` prints a Markdown table (docs/physics.md).
use axode::reproduce::{measure_scenario, A3A4Row};
use axode::scenario::Scenario;
use std::path::Path;

/// The scene of one case, written as a scene file would be (robot path relative to scenes/).
fn scene(k: usize, j: usize, dt_s: Option<f64>) -> String {
    let mut end = [90.0, 0.0, 90.0, 0.0, 90.0, 0.0];
    end[2 * (k - 1)] = 45.0;
    let end: Vec<String> = end.iter().map(|v| v.to_string()).collect();
    let physics = dt_s.map_or(String::new(), |dt| format!("[physics]\ndt_s = {dt}\n"));
    format!(
        r#"description = "A3/A4: a rod stops disk {j} of segment {k} as it bends to 45 degrees."
robot = "robots/bajo2012.toml"
duration_s = 5.0
seed = 1
reaction = "none"

[trajectory]
kind = "quintic"
psi_start_deg = [90, 0, 90, 0, 90, 0]
psi_end_deg = [{end}]
t_start_s = 0.5
duration_s = 3.0

[[obstacle]]
name = "rod"
hit = {{ segment = {k}, disk = {j}, at_s = 2.0 }}

[sensors]
preset = "ideal"
{physics}"#,
        end = end.join(", "),
    )
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |x| format!("{x:.digits$}"))
}

fn print_row(r: &A3A4Row) {
    println!(
        "| {}, {} | {:.3} | {} {:.3} | {}, {} | {} | {}, {} | {} | {} | {:.2}, {:.1} ({:.2}, {:.1}) | {:?} |",
        r.segment,
        r.disk,
        r.contact_s,
        r.instant.label(),
        r.t1_s,
        opt(r.proximal_moved_mean_deg, 2),
        opt(r.proximal_moved_max_deg, 2),
        opt(r.proximal_fraction_of_free, 2),
        opt(r.distal_extra_mean_deg, 2),
        opt(r.distal_a4_expected_deg, 2),
        opt(r.proximal_segments_max_deg, 2),
        opt(r.distal_segments_max_deg, 3),
        r.disk_moved_mm,
        r.disk_turned_deg,
        r.disk_free_moved_mm,
        r.disk_free_turned_deg,
        r.a4(),
    );
}

fn main() {
    let dt_s: Option<f64> = std::env::args().nth(1).map(|s| s.parse().expect("DT_S"));
    println!("| segment, disk | first contact s | t_1 s | proximal gaps: change after contact ° (mean, max) | fraction of free | distal gaps: extra bend vs free ° (mean, A4 expects) | proximal segments: max gap change vs free ° | distal segments: max gap change vs free ° | disk in {{B_k}} moved mm, turned ° (free) | A4 |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (k, j) in [(1, 3), (1, 5), (2, 2), (2, 4), (2, 6), (3, 3), (3, 5)] {
        let path = Path::new("scenes").join(format!("a3a4-seg{k}-disk{j}.toml"));
        let scenario = Scenario::from_toml_str(&scene(k, j, dt_s), &path).expect("valid scene");
        let rows = measure_scenario(&scenario).expect("the scene runs");
        if rows.is_empty() {
            println!("| {k}, {j} | no contact | | | | | | | | |");
        }
        for r in rows.iter().filter(|r| r.segment == k) {
            print_row(r);
        }
    }
}
