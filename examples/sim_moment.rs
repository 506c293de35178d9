use axode::math::Vec3;
use axode::robot::Robot;
use axode::sim::{gap_angles_rad, SimConfig, Simulator};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    let mut config = SimConfig::default();
    config.dt_s = a[1];
    let mut sim = Simulator::new(&robot, config).unwrap();
    sim.set_actuation(false);
    sim.apply_torque(3, 6, Vec3::new(0.0, a[0], 0.0));
    for t in [0.1, 0.5, 1.0, 2.0] {
        if let Err(e) = sim.run_until(t) {
            println!("{e}");
            break;
        }
        let g = gap_angles_rad(&sim.snapshot());
        println!(
            "t={t}: {:?}",
            g.iter()
                .map(|s| s
                    .iter()
                    .map(|x| (x.to_degrees() * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>())
                .collect::<Vec<_>>()
        );
    }
    let k1 = robot.segments[0].bending_stiffness_n_m2 / robot.segments[0].disk_pitch_m();
    let k3 = robot.segments[2].bending_stiffness_n_m2 / robot.segments[2].disk_pitch_m();
    println!(
        "expected seg1 {:.3} deg, seg3 {:.3} deg",
        (a[0] / k1).to_degrees(),
        (a[0] / k3).to_degrees()
    );
}
