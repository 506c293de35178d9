//! The step's kept geometry and the summed loads against what they replace, bit for bit.

use super::servo::Loads;
use super::Simulator;
use crate::math::Vec3;
use crate::robot::Robot;
use crate::sample::Psi;
use crate::sim::convert::to_glam_vec;
use crate::sim::SimConfig;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bent_robot(name: &str, steps: usize) -> Simulator {
    let robot = Robot::load(format!("scenes/robots/{name}.toml").as_ref()).expect("shipped robot");
    let mut sim = Simulator::new(&robot, SimConfig::default()).expect("builds");
    let psi: Vec<Psi> = (0..robot.n_segments())
        .map(|k| Psi {
            theta_l: (60.0 + 5.0 * k as f64).to_radians(),
            delta: (40.0 * k as f64).to_radians(),
        })
        .collect();
    sim.set_command(&psi).expect("a command per segment");
    for _ in 0..steps {
        sim.step().expect("a bending chain steps");
    }
    sim
}

/// After every step the kept poses are the bodies' poses and the kept paths each path's pieces
/// and length worked out afresh from them, to the bit; a snapshot reads them. A body moved
/// from outside makes them stale, and the snapshot then works the paths out again.
#[test]
fn the_kept_geometry_is_the_poses_and_the_paths_worked_out_afresh() {
    for name in ["bajo2012", "desectbot"] {
        let mut sim = bent_robot(name, 0);
        for step in 0..40 {
            sim.step().expect("steps");
            let poses = sim.poses();
            assert!(sim.is_current(&sim.geometry), "{name} step {step}");
            assert_eq!(sim.geometry.poses, poses, "{name} step {step}");
            let snap = sim.snapshot();
            for (a, path) in sim.paths.iter().enumerate() {
                let length = path.length_m(&sim.layout, &poses);
                assert_eq!(sim.geometry.paths.lengths_m()[a], length, "{name} {a}");
                assert_eq!(snap.actuators[a].length_m, length, "{name} {a}");
                let pieces: Vec<_> = path.pieces(&sim.layout, &poses).collect();
                let kept = sim.geometry.paths.pieces(a);
                assert_eq!(kept.len(), pieces.len());
                for (p, (lower, a_pt, upper, b_pt)) in kept.iter().zip(pieces) {
                    let (u, l) = crate::sim::actuation::chord(&poses, lower, a_pt, upper, b_pt);
                    assert_eq!(
                        (p.lower, p.a, p.upper, p.b, p.u, p.l_m),
                        (lower, a_pt, upper, b_pt, u, l)
                    );
                }
            }
        }
        // Moved from outside: no longer current, and the snapshot reads the new poses.
        let h = sim.bodies[3];
        let mut moved = *sim.world.bodies[h].position();
        moved.translation.x += 1e-4;
        sim.world.bodies[h].set_position(moved, false);
        assert!(!sim.is_current(&sim.geometry), "{name}");
        let poses = sim.poses();
        let snap = sim.snapshot();
        for (a, path) in sim.paths.iter().enumerate() {
            assert_eq!(
                snap.actuators[a].length_m,
                path.length_m(&sim.layout, &poses)
            );
        }
    }
}

/// Loads summed per disk and handed over once give every body the force and torque Rapier's
/// `add_force_at_point`, called load by load, gives it: the same bits, zero forces and the
/// fixed base included.
#[test]
fn a_disks_summed_load_is_what_rapier_sums_load_by_load() {
    let mut one_by_one = bent_robot("bajo2012", 20);
    let mut summed = one_by_one.fork();
    let n = one_by_one.bodies.len();
    for sim in [&mut one_by_one, &mut summed] {
        for &h in &sim.bodies[1..] {
            sim.world.bodies[h].reset_forces(false);
            sim.world.bodies[h].reset_torques(false);
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(20261225);
    let mut vector = |scale: f64| {
        Vec3::new(
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
        )
    };
    let mut loads = Vec::new();
    for i in 0..400 {
        let g = i % n;
        let force = if i % 7 == 0 {
            Vec3::zeros()
        } else {
            vector(5.0)
        };
        loads.push((g, force, vector(0.2)));
    }
    for &(g, force, point) in &loads {
        one_by_one.world.bodies[one_by_one.bodies[g]].add_force_at_point(
            to_glam_vec(&force),
            to_glam_vec(&point),
            true,
        );
    }
    let mut sums = Loads::new(&summed.world.bodies, &summed.bodies);
    for &(g, force, point) in &loads {
        sums.add(g, force, point);
    }
    sums.apply(&mut summed.world.bodies, &summed.bodies);
    for g in 0..n {
        let (a, b) = (
            &one_by_one.world.bodies[one_by_one.bodies[g]],
            &summed.world.bodies[summed.bodies[g]],
        );
        assert_eq!(a.user_force(), b.user_force(), "disk {g}");
        assert_eq!(a.user_torque(), b.user_torque(), "disk {g}");
        assert_eq!(a.is_sleeping(), b.is_sleeping(), "disk {g}");
    }
    assert_ne!(
        summed.world.bodies[summed.bodies[5]].user_force(),
        to_glam_vec(&Vec3::zeros())
    );
}
