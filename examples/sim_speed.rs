//! Speed probe: `cargo run --release --example sim_speed -- DT_S SECONDS`
use axode::robot::Robot;
use axode::sim::{SimConfig, Simulator};
use axode::synth::QuinticTrajectory;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    let traj = QuinticTrajectory::paper(3, 0.0);
    let mut sim = Simulator::new(
        &robot,
        SimConfig {
            dt_s: a[0],
            solver_iterations: a.get(2).map_or(1, |&n| n as usize),
            ..SimConfig::default()
        },
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    while sim.t_s() < a[1] {
        sim.set_command(&traj.at(sim.t_s()).0).unwrap();
        sim.step().unwrap();
    }
    let w = t0.elapsed().as_secs_f64();
    println!("{:.1}x real time ({w:.2} s wall)", a[1] / w);
}
