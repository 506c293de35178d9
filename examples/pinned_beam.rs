//! The `beam` model against the simulator's own shapes on a pinned disk (true poses, no
//! tracker): for a rod at disk DISK of segment SEG, after the first contact, how far the fitted
//! shape's disks are from the simulator's (against the constant-curvature arc's), and every
//! candidate disk's posterior cost (its disk's stationarity across its normal, as `beam` scores
//! it) over windows starting 0.05 and 0.15 s after the contact.
//!
//! `cargo run --release --no-default-features --example pinned_beam -- SEG DISK [SLACK_MM]`
//!
//! The paper's quintic (from 2.5 s on the simulator clock), a rod placed for disk DISK at 4.5 s,
//! as in `examples/pinned_isa.rs`. docs/methods.md ("`beam`") has the table this prints.
use axode::kinematics::{disk_in_base, stationarity_cost, BeamSegment, Bend, FitScales, PointLoad};
use axode::robot::Robot;
use axode::sim::{hit_rod, SimConfig, Simulator, Snapshot};
use axode::synth::QuinticTrajectory;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).map_or(2, |s| s.parse().expect("SEG"));
    let j: usize = args.get(2).map_or(4, |s| s.parse().expect("DISK"));
    let robot =
        Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let t0 = 2.5;
    let traj = QuinticTrajectory::paper(robot.segments.len(), t0);
    let psi_of = |t: f64| traj.at(t).0;
    let rod = hit_rod(&robot, &psi_of, k, j, t0 + 2.0, 0.003, 0.06, "rod");
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.add_obstacle(&rod).unwrap();
    let mut snaps: Vec<Snapshot> = Vec::new();
    while sim.t_s() < t0 + 4.0 {
        sim.set_command(&psi_of(sim.t_s())).unwrap();
        sim.step().unwrap();
        snaps.push(sim.snapshot());
    }
    let Some(tc) = sim.first_contact_s()[k - 1] else {
        println!("segment {k} disk {j}: no contact");
        return;
    };
    let seg = &robot.segments[k - 1];
    let n = seg.disks;
    let beam = BeamSegment::of(seg);
    let slack_m: f64 = args
        .get(3)
        .map_or(0.1e-3, |s| s.parse::<f64>().expect("SLACK_MM") * 1e-3);
    let scales = FitScales {
        position_m: 0.2e-3,
        angle_rad: 0.2f64.to_radians(),
        bend_rad: 1f64.to_radians(),
        force_n: 1.0,
    };
    println!("segment {k}, rod at disk {j}, first contact {tc:.3} s");
    let end_in_b = |s: &Snapshot| s.disks[k - 1][0].inverse() * s.disks[k - 1][n];
    let cmd = |t: f64| Bend::of_psi(psi_of(t)[k - 1]);
    // The model's shape with the force fitted at the true disk, against the simulator's disks
    // (the largest distance of disks 1 … N − 1 in {B_k}), and the arc's.
    println!("after s | shape error mm: beam at the true disk, arc | fitted |F| mN");
    for dt in [0.05, 0.1, 0.2, 0.4] {
        let Some(s) = snaps.iter().find(|s| s.t_s >= tc + dt) else {
            continue;
        };
        let base = s.disks[k - 1][0];
        let err = |shape: &axode::kinematics::BeamShape| {
            (1..n)
                .map(|d| {
                    let truth = (base.inverse() * s.disks[k - 1][d]).translation.vector;
                    (shape.disks_in_b[d].translation.vector - truth).norm()
                })
                .fold(0.0, f64::max)
                * 1e3
        };
        let fit = beam.fit_point_load(&end_in_b(s), cmd(s.t_s), Some(j), &scales);
        let load = PointLoad {
            disk: j,
            force_in_b: fit.force_in_b,
        };
        let free = beam.fit_point_load(&end_in_b(s), cmd(s.t_s), None, &scales);
        println!(
            "{dt:.2} | {:.2}, {:.2} | {:.0}",
            err(&beam.shape(fit.bend, Some(&load))),
            err(&beam.shape(free.bend, None)),
            fit.force_in_b.norm() * 1e3
        );
    }
    for anchor_after in [0.05, 0.15] {
        // From the detection's instant on, every hypothesis's fit and where it puts its disk in
        // the robot's base; the right one keeps its disk still.
        let ta = tc + anchor_after;
        println!(
            "from {anchor_after:.2} s after contact: window s | stationarity cost of d_1 … d_N | best"
        );
        for window in [0.05, 0.1, 0.2, 0.3, 0.4] {
            let samples: Vec<&Snapshot> = snaps
                .iter()
                .filter(|s| s.t_s >= ta && s.t_s <= ta + window)
                .step_by(2)
                .collect();
            let totals: Vec<f64> = (1..=n)
                .map(|d| {
                    // The way the free model moves disk d at the detection: the normal.
                    let free = |s: &Snapshot| {
                        (s.disks[k - 1][0] * disk_in_base(seg, psi_of(s.t_s)[k - 1], d))
                            .translation
                            .vector
                    };
                    let s_a = samples[0];
                    let s_b = snaps.iter().find(|s| s.t_s >= s_a.t_s - 0.05).unwrap();
                    let normal = (free(s_a) - free(s_b)).normalize();
                    let positions: Vec<_> = samples
                        .iter()
                        .map(|s| {
                            let base = s.disks[k - 1][0];
                            let f = beam.fit_point_load(&end_in_b(s), cmd(s.t_s), Some(d), &scales);
                            let r = base.rotation.to_rotation_matrix();
                            let y = (base * nalgebra::Point3::from(f.disk_in_b)).coords;
                            (y, r * f.disk_cov_in_b * r.transpose())
                        })
                        .collect();
                    stationarity_cost(&positions, &normal, slack_m)
                })
                .collect();
            let best = 1
                + (0..n)
                    .min_by(|a, b| totals[*a].total_cmp(&totals[*b]))
                    .unwrap();
            let text: Vec<String> = totals.iter().map(|c| format!("{c:.1}")).collect();
            println!("  {window:.2} | {} | d_{best}", text.join(" "));
        }
    }
}
