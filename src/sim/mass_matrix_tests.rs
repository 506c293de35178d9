//! The vendored Rapier's composite-rigid-body mass matrix and its articulated-body solve
//! (vendor/rapier3d-f64/AXODE.md) against independent routes: the published per-link quadratic
//! forms and their LU decomposition, Σ JᵀAJ summed here from the public body Jacobians and
//! mass properties, and those Jacobians against differences of the links' poses.

use super::build::{build, Built};
use super::config::SimConfig;
use crate::robot::Robot;
use nalgebra::{DMatrix, Matrix6xX, LU};
use rapier3d_f64::prelude::*;

fn robot(name: &str) -> Robot {
    Robot::load(format!("scenes/robots/{name}.toml").as_ref()).expect("shipped robot")
}

/// The chain's multibody (every disk hangs from one).
fn multibody(b: &mut Built) -> &mut Multibody {
    let handle = b.joints[1].expect("gap 1 has a joint");
    b.world
        .multibody_joints
        .get_mut(handle)
        .expect("in the set")
        .0
}

/// The chain bent by `bend` rad in every coordinate (alternating in sign and size) and
/// moving at `rate` rad/s (likewise), one step taken so that Rapier builds its matrices.
fn bent_and_moving(
    robot: &Robot,
    config: &SimConfig,
    by_quadform: bool,
    bend: f64,
    rate: f64,
) -> Built {
    let mut b = build(robot, config).expect("builds");
    let mb = multibody(&mut b);
    mb.set_mass_matrix_by_quadform(by_quadform);
    let n = mb.ndofs();
    let wave = |i: usize| ((i as f64) * 1.7).sin();
    let disp: Vec<f64> = (0..n).map(|i| bend * wave(i)).collect();
    mb.apply_displacements(&disp);
    for (i, v) in mb.generalized_velocity_mut().iter_mut().enumerate() {
        *v = rate * wave(i + 3);
    }
    b.world.step();
    b
}

fn relative_gap(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / a.amax()
}

#[test]
fn composite_and_quadform_mass_matrices_agree_to_rounding() {
    let cases = [
        ("bajo2012", SimConfig::default()),
        ("desectbot", SimConfig::default()),
        ("desectbot-ball", SimConfig::default()),
    ];
    for (name, config) in cases {
        let r = robot(name);
        let mut composite = bent_and_moving(&r, &config, false, 0.05, 2.0);
        let mut quadform = bent_and_moving(&r, &config, true, 0.05, 2.0);
        let (c, q) = (multibody(&mut composite), multibody(&mut quadform));
        let (mc, mq) = (
            c.augmented_mass_matrix(false),
            q.augmented_mass_matrix(false),
        );
        let gap = relative_gap(&mq, &mc);
        assert!(
            gap < 1e-12,
            "{name}: mass matrices differ by {gap:e} of the largest entry"
        );
        // With the gyroscopic and Coriolis terms (not symmetric).
        let (ac, aq) = (c.augmented_mass_matrix(true), q.augmented_mass_matrix(true));
        assert!(
            (&aq - aq.transpose()).amax() > 1e-9 * aq.amax(),
            "{name}: moving, not symmetric"
        );
        let gap = relative_gap(&aq, &ac);
        assert!(
            gap < 1e-12,
            "{name}: accelerated matrices differ by {gap:e}"
        );
    }
}

#[test]
fn the_composite_mass_matrix_is_the_sum_of_the_links_jt_a_j() {
    // At rest with no damping, armature or spring (a ball chain gets its springs from the
    // simulator, not the build), the step leaves the bent chain where it is and the mass matrix
    // is Σ_i J_iᵀ diag(m_i, I_i) J_i over the links' public Jacobians.
    let config = SimConfig {
        gap_damping_s: 0.0,
        armature_time_s: 0.0,
        ..SimConfig::default()
    };
    let b = bent_and_moving(&robot("bajo2012"), &config, false, 0.08, 0.0);
    let handle = b.joints[1].expect("gap 1 has a joint");
    let mb = b.world.multibody_joints.get(handle).expect("in the set").0;
    let n = mb.ndofs();
    let mut expected = DMatrix::zeros(n, n);
    for (i, &h) in b.bodies.iter().enumerate() {
        let j = mb.body_jacobian(i);
        let mprops = b.world.bodies[h].mass_properties();
        let mut a = DMatrix::zeros(6, 6);
        let mass = mprops.effective_mass();
        for axis in 0..3 {
            a[(axis, axis)] = mass[axis];
        }
        let i = mprops.effective_angular_inertia(); // symmetric: its upper triangle
        let upper = [
            [i.m11, i.m12, i.m13],
            [i.m12, i.m22, i.m23],
            [i.m13, i.m23, i.m33],
        ];
        for (r, row) in upper.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                a[(3 + r, 3 + c)] = v;
            }
        }
        expected += j.transpose() * a * j;
    }
    let got = mb.augmented_mass_matrix(false);
    let gap = relative_gap(&expected, &got);
    assert!(gap < 1e-12, "differs by {gap:e} of the largest entry");
}

#[test]
fn the_public_body_jacobians_are_the_links_velocities_per_coordinate() {
    // After a step on the articulated route (which reads only the joints' own columns) the
    // public Jacobians are built on first read. Column k of link i's is the velocity of its
    // centre of mass and its angular velocity per unit rate of coordinate k: central
    // differences of the link's pose over a displacement of that coordinate, and the Jacobian
    // Rapier's single-branch forward kinematics builds on its own.
    for name in ["bajo2012", "desectbot", "desectbot-ball"] {
        let r = robot(name);
        let b = bent_and_moving(&r, &SimConfig::default(), false, 0.1, 2.0);
        let handle = b.joints[1].expect("gap 1 has a joint");
        let mb = b.world.multibody_joints.get(handle).expect("in the set").0;
        assert!(
            matches!(mb.acc_inv_augmented_mass(), MassSolver::Articulated(_)),
            "{name}: the step took the articulated route"
        );
        let copy = mb.clone();
        let bodies = &b.world.bodies;
        let n = mb.ndofs();
        let eps = 1e-6;
        for (i, &h) in b.bodies.iter().enumerate() {
            let j = mb.body_jacobian(i);
            assert_eq!(j, copy.body_jacobian(i), "{name}: a clone's, link {i}");
            let mut branch = Matrix6xX::zeros(n);
            mb.forward_kinematics_single_link(bodies, i, None, Some(&mut branch));
            let gap = (j - &branch).amax();
            assert!(
                gap <= 1e-12 * branch.amax().max(1.0),
                "{name}: link {i} differs from the single-branch Jacobian by {gap:e}"
            );
            let com = bodies[h].mass_properties().local_mprops.local_com;
            let mut differences = Matrix6xX::zeros(n);
            for k in 0..n {
                let pose = |sign: f64| {
                    let mut disp = vec![0.0; n];
                    disp[k] = sign * eps;
                    mb.forward_kinematics_single_link(bodies, i, Some(&disp), None)
                };
                let (plus, minus) = (pose(1.0), pose(-1.0));
                let v = (plus * com - minus * com) / (2.0 * eps);
                let w = (plus.rotation * minus.rotation.inverse()).to_scaled_axis() / (2.0 * eps);
                for (r, x) in [v.x, v.y, v.z, w.x, w.y, w.z].into_iter().enumerate() {
                    differences[(r, k)] = x;
                }
            }
            let gap = (j - &differences).amax();
            assert!(
                gap <= 1e-7 * differences.amax().max(1.0),
                "{name}: link {i} differs from its poses' differences by {gap:e}"
            );
        }
    }
}

/// `‖m‖∞`, the largest row sum of magnitudes.
fn row_sum(m: &DMatrix<f64>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `‖A x − b‖∞ / (‖A‖∞ ‖x‖∞)`, the backward error of a solve.
fn backward_error(a: &DMatrix<f64>, x: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a * x - b).amax() / (row_sum(a) * x.amax())
}

#[test]
fn the_articulated_solve_solves_the_published_matrices() {
    // The solver the composite update leaves (articulated bodies, O(links)) against the matrix
    // the published quadratic forms assemble and its LU decomposition, on both matrices (the
    // accelerated one with the gyroscopic and Coriolis terms, solved by refinement) and on
    // several right-hand sides at once.
    for name in ["bajo2012", "desectbot", "desectbot-ball"] {
        let r = robot(name);
        let config = SimConfig::default();
        for (bend, rate) in [(0.05, 0.0), (0.05, 2.0), (0.2, 6.0)] {
            let mut composite = bent_and_moving(&r, &config, false, bend, rate);
            let mut quadform = bent_and_moving(&r, &config, true, bend, rate);
            let (c, q) = (multibody(&mut composite), multibody(&mut quadform));
            let n = c.ndofs();
            let b = DMatrix::from_fn(n, 3, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            for acc in [false, true] {
                let a = q.augmented_mass_matrix(acc);
                let mut x = b.clone();
                let solver = if acc {
                    c.acc_inv_augmented_mass()
                } else {
                    c.inv_augmented_mass()
                };
                assert!(
                    matches!(solver, MassSolver::Articulated(_)),
                    "{name}: the composite update factorizes by articulated bodies"
                );
                assert!(solver.solve_mut(&mut x), "{name} ({bend}, {rate}): solved");
                let err = backward_error(&a, &x, &b);
                assert!(
                    err < 1e-13,
                    "{name} ({bend}, {rate}, acc {acc}): backward error {err:e}"
                );
                // Both solutions against each other: x − x_lu = A⁻¹ ((A x − b) − (A x_lu − b)),
                // so they may differ by ‖A⁻¹‖∞ times the two residuals and no more.
                let lu = LU::new(a.clone());
                let expected = lu.solve(&b).expect("invertible");
                let inverse = lu.try_inverse().expect("invertible");
                let residuals = (&a * &x - &b).amax() + (&a * &expected - &b).amax();
                let bound = 1.01 * row_sum(&inverse) * residuals;
                let gap = (&x - &expected).amax();
                assert!(
                    gap <= bound,
                    "{name} ({bend}, {rate}, acc {acc}): {gap:e} off the dense LU's solution, \
                     more than the residuals allow ({bound:e})"
                );
            }
        }
    }
}

#[test]
fn the_articulated_and_published_steps_move_the_chain_alike() {
    // A second of the bent chain springing back from a fast start, stepped with the
    // articulated solve and with the published dense route: the same motion to rounding.
    let r = robot("bajo2012");
    let config = SimConfig::default();
    let mut composite = bent_and_moving(&r, &config, false, 0.2, 6.0);
    let mut quadform = bent_and_moving(&r, &config, true, 0.2, 6.0);
    for _ in 0..100 {
        composite.world.step();
        quadform.world.step();
    }
    let (c, q) = (multibody(&mut composite), multibody(&mut quadform));
    let (vc, vq) = (c.generalized_velocity(), q.generalized_velocity());
    let gap = (vc - vq).amax() / vq.amax();
    assert!(gap < 1e-8, "velocities differ by {gap:e} of the largest");
    let pose = |b: &Built| {
        let h = *b.bodies.last().expect("disks");
        b.world.bodies[h].translation()
    };
    let moved = (pose(&composite) - pose(&quadform)).length();
    assert!(moved < 1e-10, "the tip disks are {moved:e} m apart");
}
