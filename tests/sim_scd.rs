//! DESectBot's spatial cross-curved disk (SCD) skeleton in the simulator against mechanics and
//! against the seed's actuation kinematics (seed 001, eqs (11)–(14)): every gap turns about its
//! own axis only (odd gaps about the segment's x, even about y, turned by its phase), by M/k
//! under a pure moment, never beyond its ±16° stop; a tendon's path length is the sum of the
//! hinge chords of docs/physics.md "The SCD skeleton".

use axode::math::{so3_log, Vec3, THETA_0};
use axode::robot::{Robot, Skeleton};
use axode::sample::Psi;
use axode::sim::{SimConfig, Simulator, Snapshot};

fn desectbot() -> Robot {
    let path = format!(
        "{}/scenes/robots/desectbot.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Robot::load(path.as_ref()).unwrap()
}

/// Rotation vector of gap j (1-based) of segment k: log(R_{j−1}ᵀ R_j) in the lower disk's frame.
fn gap_rotation(snap: &Snapshot, k: usize, j: usize) -> Vec3 {
    let d = &snap.disks[k - 1];
    let rel = d[j - 1].rotation.inverse() * d[j].rotation;
    so3_log(&rel.to_rotation_matrix().into_inner())
}

/// Spring of one SCD gap, N·m/rad: EI/(2 p), so that the segment bends with EI about each
/// axis (half its gaps turn about it).
fn k_gap(robot: &Robot, k: usize) -> f64 {
    let s = &robot.segments[k - 1];
    s.bending_stiffness_n_m2 / (2.0 * s.disk_pitch_m())
}

/// Every gap's rotation about its own axis (rad), after checking it has none about the locked
/// axes (the other bending axis and the twist).
fn gap_angles_about_axes(robot: &Robot, snap: &Snapshot) -> Vec<Vec<f64>> {
    (1..=robot.n_segments())
        .map(|k| {
            let seg = &robot.segments[k - 1];
            (1..=seg.disks)
                .map(|j| {
                    let phi = gap_rotation(snap, k, j);
                    let a = seg.scd_gap_axis(j);
                    let off = (phi - phi.dot(&a) * a).norm();
                    assert!(
                        off < 1e-9,
                        "segment {k} gap {j} turned {off} rad off its axis"
                    );
                    phi.dot(&a)
                })
                .collect()
        })
        .collect()
}

fn settled_under(robot: &Robot, segment: usize, torque: Vec3) -> Snapshot {
    let mut sim = Simulator::new(robot, SimConfig::default()).unwrap();
    sim.set_actuation(false);
    sim.apply_torque(segment, robot.segments[segment - 1].disks, torque);
    // The gaps settle with the time constant c/k = 0.1 s (gap_damping_s): 10 of them.
    sim.run_until(1.0).unwrap();
    sim.snapshot()
}

#[test]
fn desectbot_is_built_of_scd_gaps_alternating_x_and_y_turned_with_the_phase() {
    let r = desectbot();
    for s in &r.segments {
        assert_eq!(s.skeleton, Skeleton::Scd);
        assert_eq!(s.disks % 2, 0);
        let (c, sn) = (s.actuation.phase_rad.cos(), s.actuation.phase_rad.sin());
        assert!((s.scd_gap_axis(1) - Vec3::new(c, sn, 0.0)).norm() < 1e-15);
        assert!((s.scd_gap_axis(2) - Vec3::new(-sn, c, 0.0)).norm() < 1e-15);
        assert_eq!(s.scd_gap_axis(3), s.scd_gap_axis(1));
        assert!(s.scd_gap_axis(1).dot(&s.scd_gap_axis(2)).abs() < 1e-15);
    }
}

#[test]
fn a_pure_moment_turns_every_gap_by_its_axis_component_over_k() {
    // A pure couple on the tip loads every gap with the same world moment M. A revolute's
    // spring balances the component along its axis, the joint takes the rest: β_j = (R_{j−1}
    // a_j)·M / k. On segment 1 (phase 0) a couple about x turns the odd gaps by M/k and leaves
    // the even ones straight; segment 2's axes lie at 45° and turn with segment 1.
    let r = desectbot();
    let m = 0.02; // M/k = 3.4° on segment 1, 7.0° on segment 2: inside the ±16° stops
    let snap = settled_under(&r, 2, Vec3::new(m, 0.0, 0.0));
    let angles = gap_angles_about_axes(&r, &snap);
    for (k, gaps) in angles.iter().enumerate() {
        let seg = &r.segments[k];
        for (i, beta) in gaps.iter().enumerate() {
            let j = i + 1;
            let axis_world = snap.disks[k][j - 1].rotation * seg.scd_gap_axis(j);
            let want = axis_world.dot(&Vec3::new(m, 0.0, 0.0)) / k_gap(&r, k + 1);
            assert!(
                (beta - want).abs() < 1e-4 * (m / k_gap(&r, k + 1)),
                "segment {} gap {j}: {beta} rad against {want}",
                k + 1
            );
        }
    }
    let seg1 = &angles[0];
    let full = m / k_gap(&r, 1);
    for (i, beta) in seg1.iter().enumerate() {
        let want = if i % 2 == 0 { full } else { 0.0 };
        assert!(
            (beta - want).abs() < 1e-4 * full,
            "segment 1 gap {}: {beta}",
            i + 1
        );
    }
    // Segment 2's gaps at ±45° to x share the couple as cos 45° (the first ones exactly: the
    // later axes turn with the gaps below them).
    let c45 = std::f64::consts::FRAC_1_SQRT_2 * m / k_gap(&r, 2);
    assert!((angles[1][0] - c45).abs() < 1e-4 * c45, "{}", angles[1][0]);
    assert!((angles[1][1] + c45).abs() < 0.02 * c45, "{}", angles[1][1]);
}

#[test]
fn the_stops_hold_at_sixteen_degrees_under_a_large_moment() {
    // M/k = 48° on segment 1: its odd gaps stop at ±16° (either way; measured 16.03° at the
    // first gap, the limit constraint's softness), the even ones stay straight, segment 2
    // carries nothing.
    let r = desectbot();
    let limit = r.segments[0].gap_limit_rad.unwrap();
    for sign in [1.0, -1.0] {
        let m = sign * 3.0 * limit * k_gap(&r, 1);
        let snap = settled_under(&r, 1, Vec3::new(m, 0.0, 0.0));
        let angles = gap_angles_about_axes(&r, &snap);
        for (i, beta) in angles[0].iter().enumerate() {
            let want = if i % 2 == 0 { sign * limit } else { 0.0 };
            assert!(
                (beta - want).abs() < 0.05f64.to_radians(),
                "gap {}: {}° against {}°",
                i + 1,
                beta.to_degrees(),
                want.to_degrees()
            );
        }
        // Only the ring-down of the stops' impact is left there.
        assert!(angles[1].iter().all(|b| b.abs() < 1e-6), "{:?}", angles[1]);
    }
}

/// Half the clear gap below disk j of segment k, m: how far the holes exit from the pivot
/// plane (the lower disk's top face and the upper disk's bottom face).
fn hole_drop_m(robot: &Robot, k: usize, j: usize) -> f64 {
    let seg = &robot.segments[k - 1];
    let lower = if j > 1 || k == 1 {
        seg.disk_height_m
    } else {
        robot.segments[k - 2].disk_height_m
    };
    0.5 * (seg.disk_pitch_m() - 0.5 * (lower + seg.disk_height_m))
}

/// The corrected eq (11): a straight tendon across a hinge gap bent by β, its hole at lever λ
/// towards the bend and h from the pivot plane on either side: 2ρ sin(β0 − β/2) with
/// ρ = √(h² + λ²), β0 = atan2(h, λ) (docs/physics.md "The SCD skeleton").
fn gap_chord_m(lambda_m: f64, h_m: f64, beta: f64) -> f64 {
    let rho = h_m.hypot(lambda_m);
    let beta0 = h_m.atan2(lambda_m);
    2.0 * rho * (beta0 - 0.5 * beta).sin()
}

/// The seed's eq (11) as printed: 2 r cos(δ + φ_j) sin(β0 + β/2), one β0 for every hole.
fn seed_gap_m(lever_m: f64, beta0: f64, beta: f64) -> f64 {
    2.0 * lever_m * (beta0 + 0.5 * beta).sin()
}

#[test]
fn tendon_path_lengths_are_the_hinge_chords_and_follow_the_seeds_eqs_11_to_14() {
    // Both segments bent by a commanded ψ (pull-only tendons, segment 2's through segment 1),
    // settled; every tendon's length across the gaps read from the simulated disks.
    let r = desectbot();
    let psi_deg = [(50.0, 30.0), (60.0, 120.0)];
    let psi: Vec<Psi> = psi_deg
        .iter()
        .map(|&(t, d): &(f64, f64)| Psi {
            theta_l: t.to_radians(),
            delta: d.to_radians(),
        })
        .collect();
    let mut sim = Simulator::new(&r, SimConfig::default()).unwrap();
    let straight: Vec<f64> = sim
        .snapshot()
        .actuators
        .iter()
        .map(|a| a.length_m)
        .collect();
    sim.set_command(&psi).unwrap();
    sim.run_until(3.0).unwrap();
    let snap = sim.snapshot();
    let angles = gap_angles_about_axes(&r, &snap);

    let mut worst_printed: f64 = 0.0;
    for (a, state) in snap.actuators.iter().enumerate() {
        let own = &r.segments[state.segment - 1].actuation;
        let phi = own.angle_rad(state.index);
        let hole = Vec3::new(
            own.pitch_radius_m * phi.cos(),
            own.pitch_radius_m * phi.sin(),
            0.0,
        );
        // (1) The path through every gap it crosses, from the measured gap angles: the
        // simulator's length to rounding. The lever towards the bend of a gap turning about
        // a is (p × a)·ẑ.
        let mut sum = 0.0;
        for k in 1..=state.segment {
            let seg = &r.segments[k - 1];
            for j in 1..=seg.disks {
                let lambda = hole.cross(&seg.scd_gap_axis(j)).z;
                sum += gap_chord_m(lambda, hole_drop_m(&r, k, j), angles[k - 1][j - 1]);
            }
        }
        assert!(
            (sum - state.length_m).abs() < 1e-12,
            "tendon {a}: chords {sum} m, simulator {} m",
            state.length_m
        );

        // (2) Eqs (12)–(14): m = 4 joint groups per segment each bent by θ/m in the plane δ,
        // summed over the segments the tendon runs through (eq (14)), against the simulator's
        // ΔL. The corrected eq (11) agrees to third order in θ/m plus the servo's residual;
        // the printed one misses its slope by cos β0 and its sign.
        let delta_sim = state.length_m - straight[a];
        let (mut corrected, mut printed) = (0.0, 0.0);
        for k in 1..=state.segment {
            let seg = &r.segments[k - 1];
            let theta = THETA_0 - psi[k - 1].theta_l;
            let beta = theta / 4.0;
            let lever = own.pitch_radius_m * (psi[k - 1].delta + phi).cos();
            let h = hole_drop_m(&r, k, 2);
            corrected += 4.0 * (gap_chord_m(lever, h, beta) - gap_chord_m(lever, h, 0.0));
            let beta0 = (h / own.pitch_radius_m).atan();
            printed += 4.0 * (seed_gap_m(lever, beta0, beta) - seed_gap_m(lever, beta0, 0.0));
            assert_eq!(seg.disks, 8, "four joint groups of two gaps");
        }
        // Third-order remainders of the chords, |λ| |β|³/24 a gap: 8 gaps of at most θ/4 in
        // the simulator, 4 groups of θ/4 in the seed's form; 1 µm more for the servo's
        // residual (0.15 µm measured) and the gaps' departure from the equal split.
        let bound: f64 = (1..=state.segment)
            .map(|k| {
                let beta = (THETA_0 - psi[k - 1].theta_l) / 4.0;
                12.0 * own.pitch_radius_m * beta.abs().powi(3) / 24.0
            })
            .sum::<f64>()
            + 1e-6;
        assert!(
            (corrected - delta_sim).abs() < bound,
            "tendon {a}: eqs (11)–(14) corrected give {corrected} m, the simulator {delta_sim} m \
             (bound {bound})"
        );
        // The printed eq (11) counts the length the other way (the tendon on the inside of the
        // bend lengthens) and misses by far more than the corrected one's bound (measured up to
        // 44 µm, 2.4 %, on tendon 5).
        assert!(
            printed * delta_sim < 0.0,
            "tendon {a}: {printed} against {delta_sim}"
        );
        worst_printed = worst_printed.max((printed + delta_sim).abs() / bound);
    }
    assert!(worst_printed > 3.0, "{worst_printed}");
}
