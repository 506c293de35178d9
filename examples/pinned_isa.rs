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
//! - `A4 in {W}`: the same candidates with the contact frame fixed in the robot's base instead,
//!   the base's true motion taken out (`contact_anchor = "world"`).
//!
//! docs/scenarios.md ("What the true poses say") has the table this prints.
use axode::localize::{localize_anchored, Aggregate, BaseMotion, ContactAnchor, WindowSample};
use axode::robot::Robot;
use axode::screw::{isa, twist_between};
use axode::sim::{hit_rod, SimConfig, Simulator, Snapshot};
use axode::synth::QuinticTrajectory;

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
    // The window: every physics step for 0.8 s after the contact, with the true relative twist
    // of the end disk and the true motion of the base in {B_1} (central differences).
    let i_c = snaps.iter().position(|s| s.t_s >= tc).unwrap();
    let n = robot.segments[k - 1].disks;
    let window: Vec<WindowSample> = (i_c + 1..(i_c + 80).min(snaps.len() - 1))
        .filter_map(|i| {
            let (a, s, b) = (&snaps[i - 1], &snaps[i], &snaps[i + 1]);
            let h = b.t_s - a.t_s;
            let end_in_base = |s: &Snapshot| s.disks[k - 1][0].inverse() * s.disks[k - 1][n];
            let base_in_b1 = |s: &Snapshot| s.disks[0][0].inverse() * s.disks[k - 1][0];
            let twist = twist_between(&end_in_base(a), &end_in_base(b), h);
            let sensed = isa(&end_in_base(s).translation.vector, &twist)?;
            let (psi, psi_dot) = traj.at(s.t_s);
            Some(WindowSample {
                psi: psi[k - 1],
                psi_dot: psi_dot[k - 1],
                sensed_isa_point: sensed.point,
                base: (k > 1).then(|| BaseMotion {
                    pose_in_b1: base_in_b1(s),
                    twist_in_b1: twist_between(&base_in_b1(a), &base_in_b1(b), h),
                }),
            })
        })
        .collect();
    let seg = &robot.segments[k - 1];
    let psi_c = traj.at(tc).0[k - 1];
    let row = |anchor| {
        let loc = localize_anchored(seg.length_m, n, psi_c, &window, Aggregate::Mean, anchor)
            .unwrap()
            .expect("a window with defined scores");
        let cells: Vec<String> = loc
            .candidates
            .iter()
            .map(|c| {
                let mm = c.mean_smd_m.map_or(f64::NAN, |v| v * 1e3);
                if c.disk == loc.disk {
                    format!("[{mm:.1}]")
                } else {
                    format!("{mm:.1}")
                }
            })
            .collect();
        cells.join(" ")
    };
    println!(
        "segment {k} disk {j} ({mode}, {robot_path}): first contact {tc:.3} s, {} instants",
        window.len()
    );
    println!("  A4 in {{B}}: {}", row(ContactAnchor::Base));
    println!("  A4 in {{W}}: {}", row(ContactAnchor::World));
}
