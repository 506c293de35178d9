//! Probe of the simulator: `cargo run --release --example sim_probe -- BEND_DEG DELTA_DEG [DT_S]`
use axode::kinematics::ConstrainedSegment;
use axode::math::{Iso3, Vec3};
use axode::robot::Robot;
use axode::sample::Psi;
use axode::sim::{gap_angles_rad, SimConfig, Simulator};
use std::time::Instant;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let robot = Robot::load(
        std::env::var("ROBOT")
            .unwrap_or("scenes/robots/bajo2012.toml".into())
            .as_ref(),
    )
    .unwrap();
    let n = robot.n_segments();
    let mut config = SimConfig::default();
    if let Some(dt) = a.get(2) {
        config.dt_s = *dt;
    }
    let mut sim = Simulator::new(&robot, config).unwrap();
    let target: Vec<Psi> = (0..n)
        .map(|_| Psi {
            theta_l: (90.0 - a[0]).to_radians(),
            delta: a[1].to_radians(),
        })
        .collect();
    let t0 = Instant::now();
    let ramp: f64 = 1.0;
    let mut t: f64 = 0.0;
    let t_end: f64 = a.get(3).copied().unwrap_or(3.0);
    while t < t_end {
        let f = (t / ramp).min(1.0);
        let psi: Vec<Psi> = target
            .iter()
            .map(|p| Psi {
                theta_l: std::f64::consts::FRAC_PI_2
                    + f * (p.theta_l - std::f64::consts::FRAC_PI_2),
                delta: p.delta,
            })
            .collect();
        sim.set_command(&psi).unwrap();
        if let Err(e) = sim.step() {
            println!("error: {e}");
            break;
        }
        t = sim.t_s();
    }
    println!(
        "wall {:.2} s for {:.2} s simulated",
        t0.elapsed().as_secs_f64(),
        sim.t_s()
    );
    let snap = sim.snapshot();
    let mut model = Iso3::identity();
    for k in 1..=n {
        let seg = ConstrainedSegment::free(robot.segments[k - 1].length_m).unwrap();
        let e = seg.end_disk(target[k - 1]);
        model = model
            * Iso3::from_parts(
                e.p_g_in_b.into(),
                nalgebra::UnitQuaternion::from_matrix(&e.r_g_in_b),
            );
        let sim_pose = snap.end_disk(k).unwrap();
        let dp = (sim_pose.translation.vector - model.translation.vector).norm() * 1e3;
        let da = sim_pose.rotation.angle_to(&model.rotation).to_degrees();
        println!(
            "seg {k}: pos err {dp:.3} mm, angle err {da:.3} deg, sim {:?}",
            sim_pose
                .translation
                .vector
                .map(|x| (x * 1e4).round() / 10.0)
                .as_slice()
        );
    }
    let gaps = gap_angles_rad(&snap);
    for (k, g) in gaps.iter().enumerate() {
        println!(
            "seg {} gaps deg {:?}",
            k + 1,
            g.iter()
                .map(|x| (x.to_degrees() * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
    }
    for a in &snap.actuators {
        print!(
            "{:.2}N {:.4}mm | ",
            a.tension_n,
            (a.length_m - a.commanded_m) * 1e3
        );
    }
    println!();
    let _ = Vec3::zeros();
}
