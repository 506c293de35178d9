//! Probe: a rod in the path of disk J of segment K during a quintic bend.
//! `cargo run --release --example sim_contact -- K J AT_S [DT_S]`
use axode::robot::Robot;
use axode::sample::Psi;
use axode::sim::{gap_angles_rad, hit_rod, SimConfig, Simulator};
use axode::synth::QuinticTrajectory;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (k, j, at_s) = (a[0] as usize, a[1] as usize, a[2]);
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    let mut config = SimConfig::default();
    if let Some(dt) = a.get(3) {
        config.dt_s = *dt;
    }
    // Only segment K bends, in the x–z plane (δ = 0), straight to 45° in 3 s from 0.5 s.
    let straight = Psi {
        theta_l: std::f64::consts::FRAC_PI_2,
        delta: 0.0,
    };
    let mut end = vec![straight; 3];
    end[k - 1] = Psi {
        theta_l: 45f64.to_radians(),
        delta: 0.0,
    };
    let traj = QuinticTrajectory {
        psi_start: vec![straight; 3],
        psi_end: end,
        t_start_s: 0.5,
        duration_s: 3.0,
    };
    let psi_of = |t: f64| traj.at(t).0;
    let mut rod = hit_rod(&robot, &psi_of, k, j, at_s, 0.003, 0.06, "rod");
    if let Some(f) = a.get(4) {
        rod.friction = *f;
    }
    let mut sim = Simulator::new(&robot, config).unwrap();
    // Start from the trajectory's first configuration, settled.
    sim.set_command(&psi_of(0.0)).unwrap();
    sim.run_until(0.5).unwrap();
    sim.add_obstacle(&rod).unwrap();
    let mut gaps_at_contact: Option<Vec<Vec<f64>>> = None;
    let mut printed = 0;
    let mut disk_at_contact = None;
    while sim.t_s() < 6.0 {
        sim.set_command(&psi_of(sim.t_s())).unwrap();
        if let Err(e) = sim.step() {
            println!("error {e}");
            break;
        }
        let snap = sim.snapshot();
        if !snap.contacts.is_empty() && gaps_at_contact.is_none() {
            gaps_at_contact = Some(gap_angles_rad(&snap));
            disk_at_contact = Some(snap.disks[k - 1][j]);
        }
        if !snap.contacts.is_empty()
            && printed < 3
            && (sim.t_s() * 1000.0).round() as i64 % 500 == 0
        {
            printed += 1;
            for c in &snap.contacts {
                println!(
                    "t={:.3} seg {} disk {} σ={:.2} mm dist={:.4} mm F={:.3} N",
                    snap.t_s,
                    c.segment,
                    c.disk,
                    c.sigma_m * 1e3,
                    c.distance_m * 1e3,
                    c.normal_force_n
                );
            }
        }
    }
    println!(
        "first contact: {:?} (placed at {at_s})",
        sim.first_contact_s()
    );
    let snap = sim.snapshot();
    for c in &snap.contacts {
        println!(
            "end: seg {} disk {} σ={:.2} mm (disk σ {:.2}) dist={:.4} mm F={:.3} N",
            c.segment,
            c.disk,
            c.sigma_m * 1e3,
            robot.segments[c.segment - 1].sigma_of_disk_m(c.disk) * 1e3,
            c.distance_m * 1e3,
            c.normal_force_n
        );
    }
    let end = gap_angles_rad(&snap);
    if let Some(d0) = disk_at_contact {
        let d1 = snap.disks[k - 1][j];
        println!(
            "disk {j} moved {:.3} mm and turned {:.2}° after first contact",
            (d1.translation.vector - d0.translation.vector).norm() * 1e3,
            d1.rotation.angle_to(&d0.rotation).to_degrees()
        );
    }
    if let Some(g0) = gaps_at_contact {
        for s in 0..3 {
            println!(
                "seg {} gaps at contact {:?}\n        at end     {:?}",
                s + 1,
                g0[s]
                    .iter()
                    .map(|x| (x.to_degrees() * 100.0).round() / 100.0)
                    .collect::<Vec<_>>(),
                end[s]
                    .iter()
                    .map(|x| (x.to_degrees() * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            );
        }
    }
    let _ = Psi {
        theta_l: 0.0,
        delta: 0.0,
    };
}
