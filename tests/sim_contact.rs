//! Obstacles stop what they touch, and the ground truth names what touched.

use axode::kinematics::disk_in_world;
use axode::math::Vec3;
use axode::robot::Robot;
use axode::sim::{
    gap_angles_rad, hit_rod, Compliance, Obstacle, ObstacleShape, SimConfig, Simulator, Snapshot,
};
use axode::synth::QuinticTrajectory;

fn robot() -> Robot {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");
    Robot::load(path.as_ref()).unwrap()
}

/// Segment `k` bends straight → 45° in the x–z plane over 3 s from 0.5 s; the others hold.
fn bend(k: usize) -> QuinticTrajectory {
    QuinticTrajectory::bend_one(3, k, 45f64.to_radians(), 0.5, 3.0)
}

struct Run {
    first_contact: Vec<Option<f64>>,
    at_contact: Option<Snapshot>,
    end: Snapshot,
    deepest_m: f64,
    contact_disks: Vec<(usize, usize)>,
}

fn run(obstacle: &Obstacle, traj: &QuinticTrajectory, until_s: f64) -> Run {
    let robot = robot();
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.add_obstacle(obstacle).unwrap();
    let (mut at_contact, mut deepest_m, mut contact_disks) = (None, 0.0f64, Vec::new());
    while sim.t_s() < until_s {
        sim.set_command(&traj.at(sim.t_s()).0).unwrap();
        sim.step().unwrap();
        let snap = sim.snapshot();
        for c in &snap.contacts {
            deepest_m = deepest_m.max(-c.distance_m);
            if !contact_disks.contains(&(c.segment, c.disk)) {
                contact_disks.push((c.segment, c.disk));
            }
        }
        if at_contact.is_none() && !snap.contacts.is_empty() {
            at_contact = Some(snap);
        }
    }
    Run {
        first_contact: sim.first_contact_s().to_vec(),
        at_contact,
        end: sim.snapshot(),
        deepest_m,
        contact_disks,
    }
}

#[test]
fn a_rod_in_the_path_of_a_disk_stops_it_and_the_truth_names_it() {
    let robot = robot();
    for (k, j) in [(2, 4), (1, 3), (2, 6)] {
        let traj = bend(k);
        let psi_of = |t: f64| traj.at(t).0;
        let rod = hit_rod(&robot, &psi_of, k, j, 2.0, 0.003, 0.06, "rod");
        let r = run(&rod, &traj, 3.5);
        let t_c = r.first_contact[k - 1].expect("the disk reaches the rod");
        assert!(
            (t_c - 2.0).abs() < 0.3,
            "segment {k} disk {j}: first contact at {t_c}"
        );
        // The aimed disk touches first; distal disks of the same segment may wrap onto the rod.
        assert_eq!(r.contact_disks[0], (k, j), "{:?}", r.contact_disks);
        assert!(
            r.contact_disks.iter().all(|&(s, d)| s == k && d >= j),
            "{:?}",
            r.contact_disks
        );
        let seg = &robot.segments[k - 1];
        let c = &r.at_contact.as_ref().unwrap().contacts[0];
        assert!(
            (c.sigma_m - seg.sigma_of_disk_m(j)).abs() < 0.5 * seg.disk_pitch_m(),
            "σ {}",
            c.sigma_m
        );
        assert!(r.deepest_m < 0.05e-3, "penetration {} m", r.deepest_m);
        // It stops: after first contact it does not move into the rod (along the contact
        // normal), while its free path would have carried it millimetres further in.
        let n = c.normal;
        let d0 = r.at_contact.as_ref().unwrap().disks[k - 1][j]
            .translation
            .vector;
        let into = -(r.end.disks[k - 1][j].translation.vector - d0).dot(&n);
        let free_into = -(disk_in_world(&robot, &traj.at(3.5).0, k, j)
            .translation
            .vector
            - disk_in_world(&robot, &traj.at(t_c).0, k, j)
                .translation
                .vector)
            .dot(&n);
        assert!(
            free_into > 1e-3,
            "segment {k} disk {j}: the free path only goes {free_into} m in"
        );
        assert!(
            into < 0.05e-3,
            "segment {k} disk {j} went {into} m into the rod"
        );
        // A3: a proximal constraint does not move the distal segments' shape.
        for later in k + 1..=3 {
            for g in &gap_angles_rad(&r.end)[later - 1] {
                assert!(g.abs() < 1e-3, "segment {later} bent {g} rad");
            }
        }
    }
}

#[test]
fn every_obstacle_kind_is_touched_by_the_disk_it_blocks() {
    let robot = robot();
    let traj = bend(2);
    let psi_of = |t: f64| traj.at(t).0;
    let target = disk_in_world(&robot, &psi_of(2.2), 2, 5).translation.vector;
    let ahead = target + Vec3::new(robot.segments[1].disk_radius_m + 0.004, 0.0, 0.0);
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("plate.obj");
    // A vertical plate at x = ahead.x, 40 mm wide and 8 mm tall around disk 5, in mm units.
    let (x, z) = (ahead.x * 1e3, ahead.z * 1e3);
    std::fs::write(
        &obj,
        format!(
            "v {x} -20 {a}\nv {x} 20 {a}\nv {x} 20 {b}\nv {x} -20 {b}\nf 1 2 3\nf 1 3 4\n",
            a = z - 4.0,
            b = z + 4.0
        ),
    )
    .unwrap();
    // The same plate as an STL file.
    let stl = dir.path().join("plate.stl");
    let v = |y: f64, zz: f64| stl_io::Vector::new([x as f32, y as f32, zz as f32]);
    let (za, zb) = (z - 4.0, z + 4.0);
    let tri = |a, b, c| stl_io::Triangle {
        normal: stl_io::Vector::new([-1.0, 0.0, 0.0]),
        vertices: [a, b, c],
    };
    let tris = [
        tri(v(-20.0, za), v(20.0, za), v(20.0, zb)),
        tri(v(-20.0, za), v(20.0, zb), v(-20.0, zb)),
    ];
    stl_io::write_stl(&mut std::fs::File::create(&stl).unwrap(), tris.iter()).unwrap();
    let shapes = [
        ObstacleShape::Sphere {
            center_m: ahead,
            radius_m: 0.004,
        },
        ObstacleShape::Box {
            center_m: ahead + Vec3::new(0.004, 0.0, 0.0),
            half_extents_m: Vec3::new(0.004, 0.01, 0.01),
            rotation_rad: Vec3::zeros(),
        },
        ObstacleShape::HalfSpace {
            point_m: ahead - Vec3::new(0.004, 0.0, 0.0),
            normal: Vec3::new(-1.0, 0.0, 0.0),
        },
        ObstacleShape::Mesh {
            path: obj.clone(),
            position_m: Vec3::zeros(),
            rotation_rad: Vec3::zeros(),
            scale: 1e-3,
        },
        ObstacleShape::Mesh {
            path: stl.clone(),
            position_m: Vec3::zeros(),
            rotation_rad: Vec3::zeros(),
            scale: 1e-3,
        },
    ];
    for shape in shapes {
        // A plane blocks the whole arm: the straight distal segment, swung out furthest, meets
        // it first. The bounded shapes sit in front of segment 2's disk 5.
        let segment = if matches!(shape, ObstacleShape::HalfSpace { .. }) {
            3
        } else {
            2
        };
        let ob = Obstacle {
            name: "o".into(),
            shape: shape.clone(),
            friction: 0.5,
            compliance: None,
        };
        let r = run(&ob, &traj, 3.0);
        assert!(
            r.first_contact[segment - 1].is_some(),
            "{shape:?}: no contact on segment {segment}"
        );
        assert_eq!(
            r.contact_disks[0].0, segment,
            "{shape:?}: {:?}",
            r.contact_disks
        );
        assert!(
            r.deepest_m < 0.05e-3,
            "{shape:?}: penetration {}",
            r.deepest_m
        );
    }
}

#[test]
fn a_compliant_obstacle_pushes_back_with_its_spring_force() {
    // A soft sphere set 1 mm into the straight robot's tip: at rest, the contact force on the
    // disk equals the sphere's spring force k·d, and it yields where a rigid one does not.
    let robot = robot();
    let k = 100.0;
    let run = |compliance: Option<Compliance>| {
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        let tip = sim.snapshot().disks[2][6].translation.vector;
        let center = tip + Vec3::new(robot.segments[2].disk_radius_m + 0.005 - 0.001, 0.0, 0.0);
        let shape = ObstacleShape::Sphere {
            center_m: center,
            radius_m: 0.005,
        };
        sim.add_obstacle(&Obstacle {
            name: "s".into(),
            shape,
            friction: 0.5,
            compliance,
        })
        .unwrap();
        sim.run_until(1.5).unwrap();
        let force: f64 = sim
            .snapshot()
            .contacts
            .iter()
            .map(|c| c.normal_force_n)
            .sum();
        (force, sim.soft_displacements_m().first().copied())
    };
    let (force, pushed) = run(Some(Compliance {
        stiffness_n_m: k,
        damping_n_s_m: 0.05,
    }));
    let pushed = pushed.unwrap();
    assert!(pushed > 1e-6, "the soft sphere did not yield");
    assert!(
        (force - k * pushed).abs() < 0.1 * k * pushed,
        "force {force} N vs k·d {} N",
        k * pushed
    );
    let (_, rigid) = run(None);
    assert!(rigid.is_none());
}

#[test]
fn bad_obstacles_are_errors() {
    let robot = robot();
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    let bad = Obstacle {
        name: "x".into(),
        shape: ObstacleShape::Sphere {
            center_m: Vec3::zeros(),
            radius_m: -1.0,
        },
        friction: 0.5,
        compliance: None,
    };
    assert!(sim.add_obstacle(&bad).is_err());
    let mesh = Obstacle {
        name: "m".into(),
        shape: ObstacleShape::Mesh {
            path: "/no/such.obj".into(),
            position_m: Vec3::zeros(),
            rotation_rad: Vec3::zeros(),
            scale: 1.0,
        },
        friction: 0.5,
        compliance: None,
    };
    let err = sim.add_obstacle(&mesh).unwrap_err().to_string();
    assert!(err.contains("/no/such.obj"), "{err}");
    let ok = Obstacle {
        name: "s".into(),
        shape: ObstacleShape::Sphere {
            center_m: Vec3::new(1.0, 0.0, 0.0),
            radius_m: 0.01,
        },
        friction: 0.5,
        compliance: None,
    };
    sim.add_obstacle(&ok).unwrap();
    assert!(
        sim.add_obstacle(&ok).is_err(),
        "duplicate names are refused"
    );
}
