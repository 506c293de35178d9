//! Measures assumptions A3 and A4 on the simulated robot: a rod stops disk J of segment K while
//! that segment bends straight → 45° (δ = 0) in 3 s; the others are commanded straight.
//! `cargo run --release --example a3a4 [DT_S]` prints a Markdown table (docs/physics.md).
use axode::robot::Robot;
use axode::sim::{gap_angles_rad, hit_rod, SimConfig, Simulator};
use axode::synth::QuinticTrajectory;

fn main() {
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    println!("| segment, disk | first contact s | proximal gaps: change after contact ° (mean, max) | distal gaps: extra bend vs free ° (mean) | proximal segments: max gap change ° | distal segments: max gap change ° | disk moved mm, turned ° |");
    println!("|---|---|---|---|---|---|---|");
    for (k, j) in [(1, 3), (1, 5), (2, 2), (2, 4), (2, 6), (3, 3), (3, 5)] {
        let traj = QuinticTrajectory::bend_one(3, k, 45f64.to_radians(), 0.5, 3.0);
        let psi_of = |t: f64| traj.at(t).0;
        let rod = hit_rod(&robot, &psi_of, k, j, 2.0, 0.003, 0.06, "rod");
        let dt_s = std::env::args()
            .nth(1)
            .map_or(SimConfig::default().dt_s, |s| s.parse().unwrap());
        let mut sim = Simulator::new(
            &robot,
            SimConfig {
                dt_s,
                ..SimConfig::default()
            },
        )
        .unwrap();
        sim.add_obstacle(&rod).unwrap();
        let mut at = None;
        while sim.t_s() < 5.0 {
            sim.set_command(&psi_of(sim.t_s())).unwrap();
            sim.step().unwrap();
            if at.is_none() && sim.first_contact_s()[k - 1].is_some() {
                at = Some(sim.snapshot());
            }
        }
        let (Some(at), end) = (at, sim.snapshot()) else {
            println!("| {k}, {j} | no contact | | | | | |");
            continue;
        };
        let (g0, g1) = (gap_angles_rad(&at), gap_angles_rad(&end));
        let d = |a: f64| a.to_degrees();
        let prox: Vec<f64> = (0..j).map(|i| d(g1[k - 1][i] - g0[k - 1][i])).collect();
        let n = robot.segments[k - 1].disks;
        let free = 45.0 / n as f64;
        let dist: Vec<f64> = (j..n).map(|i| d(g1[k - 1][i]) - free).collect();
        let seg_change = |s: usize| {
            (0..g0[s].len())
                .map(|i| d((g1[s][i] - g0[s][i]).abs()))
                .fold(0.0, f64::max)
        };
        let prox_segs = (0..k - 1).map(seg_change).fold(0.0, f64::max);
        let dist_segs = (k..3).map(seg_change).fold(0.0, f64::max);
        let (p0, p1) = (at.disks[k - 1][j], end.disks[k - 1][j]);
        println!(
            "| {k}, {j} | {:.3} | {:.2}, {:.2} | {} | {} | {} | {:.2}, {:.1} |",
            sim.first_contact_s()[k - 1].unwrap(),
            prox.iter().sum::<f64>() / prox.len() as f64,
            prox.iter().cloned().fold(f64::MIN, f64::max),
            if dist.is_empty() {
                "–".to_string()
            } else {
                format!("{:.2}", dist.iter().sum::<f64>() / dist.len() as f64)
            },
            if k == 1 {
                "–".to_string()
            } else {
                format!("{prox_segs:.2}")
            },
            if k == 3 {
                "–".to_string()
            } else {
                format!("{dist_segs:.3}")
            },
            (p1.translation.vector - p0.translation.vector).norm() * 1e3,
            p1.rotation.angle_to(&p0.rotation).to_degrees()
        );
    }
}
