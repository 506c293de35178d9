//! Where a segment's ISA goes when a rod pins one of its disks, measured on true poses (no
//! tracker, no estimator): the scores of Algorithm 2's candidates d_0 … d_N on the exact
//! relative twist of the end disk, so what is left is the simulated mechanics alone.
//!
//! `cargo run --release --no-default-features --example pinned_isa -- SEG DISK [MODE] [ROBOT]`
//!
//! The paper's quintic (from 2.5 s on the simulator clock), a rod placed for disk DISK of
//! segment SEG at 4.5 s. MODE: `all` (every segment follows the quintic, as in the scenes),
//! `hold` (the segments proximal to SEG are commanded still), `alone` (only SEG moves). ROBOT
//! defaults to `scenes/robots/bajo2012.toml`. Two rows are printed, each the mean over 0.8 s after
//! the first contact of the distance between the true ISA point and a candidate's, in mm:
//! - `A4 in {B}`: the candidates of eqs 1–12 (the contact frame fixed in the segment's base);
//! - `A4 in {W}`: the same candidates with the contact frame fixed in the world instead, the
//!   base's true motion since the contact taken out (G = ΔB⁻¹·G_model, ΔB = B(t_c)⁻¹·B(t)).
//!
//! docs/scenarios.md ("What the true poses say") has the table this prints.
use axode::kinematics::ConstrainedSegment;
use axode::math::{so3_log, Iso3};
use axode::robot::Robot;
use axode::screw::{isa, Twist};
use axode::sim::{hit_rod, SimConfig, Simulator, Snapshot};
use axode::synth::QuinticTrajectory;
use nalgebra::{Translation3, UnitQuaternion};

/// The twist of a pose sampled at t − h/2 and t + h/2, as central differences.
fn twist(a: &Iso3, b: &Iso3, h: f64) -> Twist {
    Twist {
        v: (b.translation.vector - a.translation.vector) / h,
        omega: so3_log(
            &(b.rotation * a.rotation.inverse())
                .to_rotation_matrix()
                .into_inner(),
        ) / h,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).map_or(2, |s| s.parse().expect("SEG"));
    let j: usize = args.get(2).map_or(4, |s| s.parse().expect("DISK"));
    let mode = args.get(3).map_or("all", |s| s.as_str());
    let robot_path = args
        .get(4)
        .map_or("scenes/robots/bajo2012.toml", |s| s.as_str());
    let robot = Robot::load(robot_path.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let t0 = 2.5;
    let mut traj = QuinticTrajectory::paper(robot.segments.len(), t0);
    for s in 1..=robot.segments.len() {
        let still = match mode {
            "all" => false,
            "hold" => s < k,
            "alone" => s != k,
            other => panic!("MODE is all, hold or alone, not {other}"),
        };
        if still {
            traj.psi_end[s - 1] = traj.psi_start[s - 1];
        }
    }
    let psi_of = |t: f64| traj.at(t).0;
    let rod = hit_rod(&robot, &psi_of, k, j, t0 + 2.0, 0.003, 0.06, "rod");
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.add_obstacle(&rod).unwrap();
    let mut snaps: Vec<Snapshot> = Vec::new();
    while sim.t_s() < t0 + 5.0 {
        sim.set_command(&psi_of(sim.t_s())).unwrap();
        sim.step().unwrap();
        snaps.push(sim.snapshot());
    }
    let Some(tc) = sim.first_contact_s()[k - 1] else {
        println!("segment {k} disk {j} ({mode}): no contact");
        return;
    };
    let seg = &robot.segments[k - 1];
    let n = seg.disks;
    let psi_c = traj.at(tc).0[k - 1];
    let models: Vec<ConstrainedSegment> = (0..=n)
        .map(|d| {
            let sigma = (seg.length_m * d as f64 / n as f64).min(seg.length_m);
            ConstrainedSegment::new(seg.length_m, sigma, psi_c).unwrap()
        })
        .collect();
    let i_c = snaps.iter().position(|s| s.t_s >= tc).unwrap();
    let base_at_contact = snaps[i_c].disks[k - 1][0];
    let (mut in_b, mut in_w, mut count) = (vec![0.0; n + 1], vec![0.0; n + 1], 0);
    let end_in_base = |s: &Snapshot| s.disks[k - 1][0].inverse() * s.disks[k - 1][n];
    // The model's end disk in the current base frame when its contact frame is fixed in {W}.
    let world_fixed = |m: &ConstrainedSegment, s: &Snapshot| {
        let g = m.end_disk(traj.at(s.t_s).0[k - 1]);
        let g = Iso3::from_parts(
            Translation3::from(g.p_g_in_b),
            UnitQuaternion::from_matrix(&g.r_g_in_b),
        );
        (base_at_contact.inverse() * s.disks[k - 1][0]).inverse() * g
    };
    for i in i_c + 1..(i_c + 80).min(snaps.len() - 1) {
        let (a, s, b) = (&snaps[i - 1], &snaps[i], &snaps[i + 1]);
        let h = b.t_s - a.t_s;
        let g = end_in_base(s);
        let Some(sensed) = isa(
            &g.translation.vector,
            &twist(&end_in_base(a), &end_in_base(b), h),
        ) else {
            continue;
        };
        let (psi, psi_dot) = traj.at(s.t_s);
        count += 1;
        for (d, m) in models.iter().enumerate() {
            let tw = m.twist(psi[k - 1], psi_dot[k - 1]);
            if let Some(e) = isa(&m.end_disk(psi[k - 1]).p_g_in_b, &tw) {
                in_b[d] += (e.point - sensed.point).norm();
            }
            let (ea, es, eb) = (world_fixed(m, a), world_fixed(m, s), world_fixed(m, b));
            if let Some(e) = isa(&es.translation.vector, &twist(&ea, &eb, h)) {
                in_w[d] += (e.point - sensed.point).norm();
            }
        }
    }
    let row = |x: &[f64]| {
        let best = (0..x.len()).min_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
        let cells: Vec<String> = x
            .iter()
            .enumerate()
            .map(|(d, v)| {
                let mm = v / count as f64 * 1e3;
                if d == best {
                    format!("[{mm:.1}]")
                } else {
                    format!("{mm:.1}")
                }
            })
            .collect();
        cells.join(" ")
    };
    println!(
        "segment {k} disk {j} ({mode}, {robot_path}): first contact {tc:.3} s, {count} instants"
    );
    println!("  A4 in {{B}}: {}", row(&in_b));
    println!("  A4 in {{W}}: {}", row(&in_w));
}
