//! The `beam` localizer's model and its use: the beam without a force is the
//! constant-curvature arc (eqs 4–5); a small tip force bends it as the closed form of a beam
//! whose total bending the lines hold (F·L³/12EI in the continuum limit); its compliance is
//! symmetric (Maxwell–Betti); the fit recovers a force it was given; against the simulator's own
//! shapes on a pinned disk it is closer than the arc; and, on a simulated rod, the method answers
//! with a posterior within a disk of the touched one.

use axode::kinematics::{disk_in_base, BeamSegment, Bend, FitScales, PointLoad};
use axode::math::Vec3;
use axode::method::MethodConfig;
use axode::observe::NoObserver;
use axode::robot::{Robot, Segment};
use axode::run::run_methods;
use axode::sample::Psi;
use axode::scenario::Catalogue;
use axode::sim::{hit_rod, SimConfig, Simulator};
use axode::synth::QuinticTrajectory;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn robot() -> Robot {
    Robot::load(Path::new(ROOT).join("scenes/robots/bajo2012.toml").as_ref()).unwrap()
}

fn load(disk: usize, f: Vec3) -> PointLoad {
    PointLoad {
        disk,
        force_in_b: f,
    }
}

#[test]
fn without_a_force_every_disk_is_on_the_constant_curvature_arc() {
    let robot = robot();
    for seg in &robot.segments {
        let beam = BeamSegment::of(seg);
        for psi in [
            Psi {
                theta_l: 1.2,
                delta: 0.0,
            },
            Psi {
                theta_l: 0.9,
                delta: -2.1,
            },
            Psi {
                theta_l: 1.5,
                delta: 1.0,
            },
        ] {
            let shape = beam.shape(Bend::of_psi(psi), None);
            for j in 0..=seg.disks {
                let arc = disk_in_base(seg, psi, j);
                let d = (shape.disks_in_b[j].translation.vector - arc.translation.vector).norm();
                let a = shape.disks_in_b[j].rotation.angle_to(&arc.rotation);
                assert!(
                    d < 1e-12 && a < 1e-12,
                    "disk {j} at {psi:?}: {d} m, {a} rad"
                );
            }
        }
    }
}

/// A straight segment of many gaps with a small lateral force at its end disk: with the total
/// bending held, gap m turns by F(a_m − ā)/k (a_m its lever arm), and the tip moves by
/// Σ a_m·β_m, which tends to F·L³/(12·EI) as the gaps shrink (a clamped–guided beam).
#[test]
fn a_small_tip_force_bends_it_as_a_beam_whose_total_bending_is_held() {
    let mut seg: Segment = robot().segments[1].clone();
    let f = 1e-5;
    let tip = |seg: &Segment| {
        let shape =
            BeamSegment::of(seg).shape(Bend::default(), Some(&load(seg.disks, Vec3::x() * f)));
        assert!(shape.converged);
        shape.disks_in_b[seg.disks].translation.vector.x
    };
    // Discrete closed form.
    let (l, n) = (seg.length_m, seg.disks);
    let h = l / n as f64;
    let k = seg.bending_stiffness_n_m2 / h;
    let arms: Vec<f64> = (1..=n).map(|m| l - (m as f64 - 0.5) * h).collect();
    let mean = arms.iter().sum::<f64>() / n as f64;
    let closed: f64 = arms.iter().map(|a| a * f * (a - mean) / k).sum();
    let got = tip(&seg);
    assert!(
        (got - closed).abs() < 1e-3 * closed.abs(),
        "{got} vs {closed}"
    );
    // Continuum limit.
    seg.disks = 400;
    let beam_limit = f * l.powi(3) / (12.0 * seg.bending_stiffness_n_m2);
    let got = tip(&seg);
    assert!(
        (got - beam_limit).abs() < 1e-3 * beam_limit,
        "{got} vs {beam_limit}"
    );
}

/// Small forces on a bent segment: the displacement of disk a along u under a force along v at
/// disk b equals that of b along v under the same force along u at a (the compliance of an
/// elastic structure is symmetric).
#[test]
fn its_compliance_is_symmetric() {
    let robot = robot();
    let seg = &robot.segments[2];
    let beam = BeamSegment::of(seg);
    let bend = Bend::of_psi(Psi {
        theta_l: 0.9,
        delta: 0.7,
    });
    let rest = beam.shape(bend, None);
    let f = 1e-6;
    let (u, v) = (
        Vec3::new(1.0, 0.3, -0.2).normalize(),
        Vec3::new(-0.4, 1.0, 0.5).normalize(),
    );
    for (a, b) in [(2, 5), (3, 6), (1, 4)] {
        let moved = |at: usize, dir: &Vec3, watch: usize, along: &Vec3| {
            let shape = beam.shape(bend, Some(&load(at, dir * f)));
            (shape.disks_in_b[watch].translation.vector - rest.disks_in_b[watch].translation.vector)
                .dot(along)
        };
        let ab = moved(b, &v, a, &u);
        let ba = moved(a, &u, b, &v);
        assert!(
            (ab - ba).abs() < 0.02 * ab.abs().max(ba.abs()),
            "disks {a},{b}: {ab} vs {ba}"
        );
    }
}

#[test]
fn the_fit_recovers_a_force_it_was_given() {
    let robot = robot();
    let seg = &robot.segments[1];
    let beam = BeamSegment::of(seg);
    let commanded = Bend::of_psi(Psi {
        theta_l: 1.1,
        delta: 0.4,
    });
    let force = Vec3::new(0.02, -0.01, 0.0);
    let truth = beam.shape(commanded, Some(&load(4, force)));
    let scales = FitScales {
        position_m: 1e-6,
        angle_rad: 1e-5,
        bend_rad: 1e-2,
        force_n: 10.0,
    };
    let fit = beam.fit_point_load(&truth.disks_in_b[seg.disks], commanded, Some(4), &scales);
    let lateral = |f: Vec3| Vec3::new(f.x, f.y, 0.0);
    assert!(
        (lateral(fit.force_in_b) - lateral(force)).norm() < 0.05 * force.norm(),
        "{:?} vs {force:?}",
        fit.force_in_b
    );
    let on_truth = (fit.disk_in_b - truth.disks_in_b[4].translation.vector).norm();
    assert!(on_truth < 1e-4, "disk 4 {on_truth} m off");
    assert!(fit.cost < 1.0, "cost {}", fit.cost);
}

/// The fit's log evidence, −cost − ½ ln det JᵀJ (Laplace), against the integral it stands for:
/// ln ∫ exp(−½‖r(x)‖²) dx / (2π)^{n/2} over the scaled unknowns (their priors are unit normals),
/// summed on a grid for the no-contact fit's two unknowns, with the residuals written out here
/// from the fit's definition.
#[test]
fn the_fits_log_evidence_is_the_integral_laplace_approximates() {
    let robot = robot();
    let beam = BeamSegment::of(&robot.segments[1]);
    let commanded = Bend::of_psi(Psi {
        theta_l: 1.1,
        delta: 0.4,
    });
    let scales = FitScales {
        position_m: 5e-5,
        angle_rad: 1e-2,
        bend_rad: 2e-3,
        force_n: 1.0,
    };
    // Sensed: the arc of a bending 1.5 mrad off the command, so the prior and the data pull
    // apart.
    let sensed = beam.shape(
        Bend {
            x: commanded.x + 1.5e-3,
            y: commanded.y - 1e-3,
        },
        None,
    );
    let end_in_b = sensed.disks_in_b[beam.gaps];
    let fit = beam.fit_point_load(&end_in_b, commanded, None, &scales);
    let half_sq = |x0: f64, x1: f64| {
        let bend = Bend {
            x: commanded.x + x0 * scales.bend_rad,
            y: commanded.y + x1 * scales.bend_rad,
        };
        let end = beam.shape(bend, None).disks_in_b[beam.gaps];
        let dp = (end.translation.vector - end_in_b.translation.vector) / scales.position_m;
        let tilt = (end_in_b.rotation.inverse() * end.rotation).scaled_axis() / scales.angle_rad;
        0.5 * (x0 * x0 + x1 * x1 + dp.norm_squared() + tilt.x * tilt.x + tilt.y * tilt.y)
    };
    let (h, half_width) = (0.02, 200);
    let mut total = 0.0;
    for a in -half_width..=half_width {
        for b in -half_width..=half_width {
            total += (-half_sq(a as f64 * h, b as f64 * h)).exp() * h * h;
        }
    }
    let integral = (total / (2.0 * std::f64::consts::PI)).ln();
    println!("Laplace {:.5}, integral {integral:.5}", fit.log_evidence);
    assert!(
        (fit.log_evidence - integral).abs() < 1e-3,
        "Laplace {} vs the integral {integral}",
        fit.log_evidence
    );
}

#[test]
fn on_a_rod_at_segment_3_it_answers_within_a_disk_with_a_posterior() {
    let scene = Catalogue::Embedded.load("single-seg3").unwrap();
    let t = run_methods(
        &scene,
        &[MethodConfig::parse("beam").unwrap()],
        0,
        1,
        &mut NoObserver,
    )
    .unwrap();
    let truth = t
        .ground_truth
        .iter()
        .find(|g| g.segment == 3)
        .expect("segment 3 touched");
    let seg3 = &t.results.segments[2];
    let loc = seg3.localization.as_ref().expect("segment 3 localized");
    assert!(
        loc.disk.abs_diff(truth.disk) <= 1,
        "disk {} for {}",
        loc.disk,
        truth.disk
    );
    // The disks and no contact share the whole probability; the rod's pull is no free shape.
    let no_contact = loc.no_contact.expect("beam weighs no contact");
    let total: f64 = loc.posterior.iter().sum::<f64>() + no_contact;
    assert!((total - 1.0).abs() < 1e-9 && loc.posterior.len() == 6);
    assert!(no_contact < 0.01, "no contact {no_contact}");
    assert_eq!(loc.probability, Some(loc.posterior[loc.disk - 1]));
    assert!(loc.force_n.is_some());
}

/// The rod on segment 3 loads segment 2's end disk too (A3), and segment 2's detector says so.
/// On its own evidence alone (answering before the arm's window closes, `evidence_mm`), segment
/// 2's posterior takes that load for a contact of its own; with segment 3's contact as a
/// hypothesis (`distal_s`) it weighs it as segment 3's. Joined to the arm's posterior (the
/// default) segment 2 is no contact of its own either way, and segment 3 keeps its own.
#[test]
fn a_distal_contact_explains_the_load_on_a_proximal_segment() {
    let scene = Catalogue::Embedded.load("single-seg3").unwrap();
    let methods = [
        MethodConfig::parse("beam:distal_s=0,evidence_mm=10").unwrap(),
        MethodConfig::parse("beam:evidence_mm=10").unwrap(),
        MethodConfig::parse("beam:distal_s=0").unwrap(),
        MethodConfig::parse("beam").unwrap(),
    ];
    let t = run_methods(&scene, &methods, 0, 1, &mut NoObserver).unwrap();
    assert!(t.ground_truth.iter().all(|g| g.segment == 3));
    let loc = |m: usize, k: usize| {
        let seg = &t.methods[m].results.segments[k - 1];
        seg.localization
            .as_ref()
            .unwrap_or_else(|| panic!("segment {k} localized by method {m}"))
    };
    let no_contact = |m: usize, k: usize| loc(m, k).no_contact.expect("beam weighs no contact");
    assert!(
        loc(0, 2).segment_posterior.is_empty() && loc(1, 2).segment_posterior.is_empty(),
        "segment 2 answered before the arm's window closed (this test's premise)"
    );
    assert!(no_contact(0, 2) < 0.5, "alone: {}", no_contact(0, 2));
    assert!(
        no_contact(1, 2) > 0.5,
        "with segment 3's: {}",
        no_contact(1, 2)
    );
    for m in [2, 3] {
        assert!(
            no_contact(m, 2) > 0.5,
            "joined, method {m}: {}",
            no_contact(m, 2)
        );
        assert!(no_contact(m, 3) < 0.01, "segment 3: {}", no_contact(m, 3));
    }
    // Segment 3 answers the same either way: it has no distal segment.
    assert_eq!(loc(2, 3), loc(3, 3));
}

/// On lines that rub, `line_friction = robot` gives the detector and the force the capstan model
/// of the lines: free motion raises nothing (the ideal statics alarm, and the posterior weighs
/// segment 3's alarm as no contact), a rod on segment 1 is localized within a disk with a force.
#[test]
fn on_rubbing_lines_its_capstan_model_keeps_free_motion_quiet_and_finds_the_rod() {
    let rubbing =
        axode::sweep::GridPoint::parse_assignments(&["line_friction=robot".into()]).unwrap();
    let free = rubbing
        .apply(&Catalogue::Embedded.load("free-motion").unwrap())
        .unwrap();
    let methods = [
        MethodConfig::parse("beam").unwrap(),
        MethodConfig::parse("beam:line_friction=robot").unwrap(),
    ];
    let t = run_methods(&free, &methods, 0, 1, &mut NoObserver).unwrap();
    let detected = |m: usize| t.methods[m].results.segments.iter().any(|s| s.detected);
    assert!(
        detected(0),
        "the ideal statics should alarm on rubbing lines"
    );
    // What the ideal statics take for a contact on segment 3, the trackers see as its free
    // shape: no contact.
    let seg3 = t.methods[0].results.segments[2]
        .localization
        .as_ref()
        .expect("segment 3's false alarm localized");
    assert!(
        seg3.no_contact.is_some_and(|p| p > 0.99),
        "{:?}",
        seg3.no_contact
    );
    assert!(!detected(1), "the capstan model alarmed in free motion");
    let rod = rubbing
        .apply(&Catalogue::Embedded.load("single-seg1").unwrap())
        .unwrap();
    let t = run_methods(&rod, &methods[1..], 0, 1, &mut NoObserver).unwrap();
    let truth = t.ground_truth.iter().find(|g| g.segment == 1).unwrap();
    let loc = t.methods[0].results.segments[0]
        .localization
        .as_ref()
        .expect("segment 1 localized");
    assert!(
        loc.disk.abs_diff(truth.disk) <= 1,
        "{} for {}",
        loc.disk,
        truth.disk
    );
    assert!(loc.force_n.is_some());
}

/// The arm's posterior weighs every segment over one window, whichever the detector named: on
/// rubbing lines the capstan detector takes a rod on segment 2 for segment 1's contact first,
/// and the posterior puts it on segment 2; every answer of the window carries the same one.
#[test]
fn the_arms_posterior_names_the_touched_segment_the_detector_missed_first() {
    let rubbing =
        axode::sweep::GridPoint::parse_assignments(&["line_friction=robot".into()]).unwrap();
    let rod = rubbing
        .apply(&Catalogue::Embedded.load("localize-seg2").unwrap())
        .unwrap();
    let methods = [MethodConfig::parse("beam:line_friction=robot").unwrap()];
    let t = run_methods(&rod, &methods, 0, 1, &mut NoObserver).unwrap();
    assert!(t.ground_truth.iter().all(|g| g.segment == 2));
    let segments = &t.methods[0].results.segments;
    let first = segments
        .iter()
        .filter_map(|s| s.detected_at_s.map(|d| (d, s.segment)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("the rod is detected");
    assert_eq!(
        first.1, 1,
        "the detector's first call (this test's premise)"
    );
    let answers: Vec<&Vec<f64>> = segments
        .iter()
        .filter_map(|s| s.localization.as_ref())
        .map(|l| &l.segment_posterior)
        .collect();
    assert!(answers.len() >= 2, "segments 1 and 2 answer");
    for p in &answers {
        assert_eq!(p.len(), 4, "none and three segments: {p:?}");
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{p:?}");
        assert!(p[2] > 0.5, "segment 2: {p:?}");
        assert_eq!(*p, answers[0]);
    }
}

/// Collects the first method's posteriors while they gather.
#[derive(Default)]
struct Beliefs(Vec<(f64, usize, axode::localize::Localization)>);

impl axode::observe::RunObserver for Beliefs {
    fn wants_beliefs(&self) -> bool {
        true
    }
    fn beliefs(&mut self, t_s: f64, beliefs: &[(usize, axode::localize::Localization)]) {
        self.0
            .extend(beliefs.iter().map(|(k, b)| (t_s, *k, b.clone())));
    }
}

/// Between a detection and its answer the posterior is there at every sample for a viewer: one
/// joint posterior over the arm (the segment's disks and its no contact sum to one, and to the
/// arm's share of the segment), sharpening towards the answer, which it does not change.
#[test]
fn its_posterior_sharpens_sample_by_sample_until_the_answer() {
    let scene = Catalogue::Embedded.load("single-seg1").unwrap();
    let methods = [MethodConfig::parse("beam").unwrap()];
    let mut seen = Beliefs::default();
    let t = run_methods(&scene, &methods, 0, 1, &mut seen).unwrap();
    let quiet = run_methods(&scene, &methods, 0, 1, &mut NoObserver).unwrap();
    assert_eq!(
        t.methods[0].results.segments, quiet.methods[0].results.segments,
        "watching the posterior changed the answers"
    );
    let seg1 = &t.methods[0].results.segments[0];
    let answer = seg1.localization.as_ref().expect("segment 1 localized");
    let detected_s = seg1.detected_at_s.expect("segment 1 detected");
    let answered_s = answer.available_s.expect("the answer's instant");
    let beliefs: Vec<_> = seen.0.iter().filter(|(_, k, _)| *k == 1).collect();
    // One per sample from the second after the detection (two samples make a posterior) up to
    // the one before the answer, at 80 Hz.
    let expected = ((answered_s - detected_s) * 80.0).round() as usize - 1;
    assert!(
        beliefs.len() + 1 >= expected && beliefs.len() <= expected,
        "{} beliefs over {detected_s}..{answered_s} s",
        beliefs.len()
    );
    for (t_s, _, b) in &beliefs {
        assert!(*t_s > detected_s && *t_s < answered_s);
        let none = b.no_contact.expect("beam weighs no contact");
        assert!((b.posterior.iter().sum::<f64>() + none - 1.0).abs() < 1e-9);
        assert!((b.segment_posterior.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert!((b.segment_posterior[1] - (1.0 - none)).abs() < 1e-12);
        assert_eq!(b.probability, Some(b.posterior[b.disk - 1]));
    }
    let (first, last) = (&beliefs[0].2, &beliefs[beliefs.len() - 1].2);
    let p = |b: &axode::localize::Localization| b.probability.unwrap();
    assert!(
        p(first) < 0.5 && p(answer) > 0.8 && p(last) > p(first),
        "first {}, last {}, answer {}",
        p(first),
        p(last),
        p(answer)
    );
    assert_eq!(last.disk, answer.disk);
    // The answer is the same joint posterior: the segment's disks sum to the arm's share.
    let share = answer.segment_posterior[1];
    assert!((answer.posterior.iter().sum::<f64>() - share).abs() < 1e-9);
}

/// A run that ends while the posterior gathers loses nothing: the segment is detected and not
/// localized, and its posterior so far is in the results, beside the terminal report's line.
#[test]
fn a_run_cut_short_keeps_the_posterior_it_was_gathering() {
    let methods = [MethodConfig::parse("beam").unwrap()];
    let run = |scene: &axode::scenario::Scenario| {
        run_methods(scene, &methods, 0, 1, &mut NoObserver).unwrap()
    };
    let mut scene = Catalogue::Embedded.load("single-seg1").unwrap();
    let whole = run(&scene);
    let seg1 = &whole.methods[0].results.segments[0];
    let detected_s = seg1.detected_at_s.expect("segment 1 detected");
    assert!(seg1.localization.is_some() && seg1.pending_localization.is_none());
    // Cut 0.3 s after the detection, before the answer (0.6 s of evidence at least).
    scene.duration_s = detected_s + 0.3;
    let cut = run(&scene);
    let seg1 = &cut.methods[0].results.segments[0];
    assert_eq!(seg1.detected_at_s, Some(detected_s));
    assert!(seg1.localization.is_none(), "answered before the cut");
    let pending = seg1
        .pending_localization
        .as_ref()
        .expect("the posterior so far is kept");
    let none = pending.no_contact.expect("beam weighs no contact");
    assert!((pending.posterior.iter().sum::<f64>() + none - 1.0).abs() < 1e-9);
    assert_eq!(
        pending.probability,
        Some(pending.posterior[pending.disk - 1])
    );
    assert!(pending.force_n.is_none(), "a belief carries no force");
    let text = cut.methods[0].results.to_text();
    assert!(
        text.contains("the run ended while its evidence was gathering"),
        "{text}"
    );
}

/// `evidence_mm` ends the evidence once the commanded robot has moved the segment's end disk that
/// far: a short distance answers sooner than `evidence_s`, one the command never covers answers
/// exactly as without it.
#[test]
fn evidence_mm_answers_once_the_command_has_moved_that_far() {
    let scene = Catalogue::Embedded.load("single-seg3").unwrap();
    let methods = [
        // The arm's window at evidence_s (arm_mm = 0), so that the whole evidence's answer
        // comes when it is complete; the disks stop there too (gather = evidence), as
        // `evidence_mm`'s, which answer without the window, do.
        MethodConfig::parse("beam:arm_mm=0,gather=evidence").unwrap(),
        MethodConfig::parse("beam:arm_mm=0,evidence_mm=5").unwrap(),
        MethodConfig::parse("beam:arm_mm=0,evidence_mm=1000").unwrap(),
    ];
    let t = run_methods(&scene, &methods, 0, 1, &mut NoObserver).unwrap();
    let seg3 = |m: usize| {
        let s = &t.methods[m].results.segments[2];
        let loc = s.localization.clone().expect("segment 3 localized");
        (s.detected_at_s.expect("segment 3 detected"), loc)
    };
    let (detected_s, whole) = seg3(0);
    let (_, short) = seg3(1);
    let (_, never) = seg3(2);
    assert_eq!(never, whole, "a distance never covered changed the answer");
    assert!(!whole.segment_posterior.is_empty() && short.segment_posterior.is_empty());
    let waited = |l: &axode::localize::Localization| l.available_s.unwrap() - detected_s;
    assert!((waited(&whole) - 0.6).abs() < 0.02, "{}", waited(&whole));
    // The end disk is commanded at about 24 mm/s there: 5 mm take about 0.2 s.
    assert!(
        waited(&short) > 0.1 && waited(&short) < 0.35,
        "{}",
        waited(&short)
    );
}

/// The end pose's scales and the normals' span are per segment: each segment's answer is the one
/// a uniform configuration with that segment's values gives.
#[test]
fn its_scales_are_chosen_per_segment() {
    let methods = [
        MethodConfig::parse("beam").unwrap(),
        MethodConfig::parse("beam:position_mm=0.2,angle_deg=0.2,normal_span_s=0.5").unwrap(),
        MethodConfig::parse("beam:position_mm=0.5,angle_deg=0.5,normal_span_s=1").unwrap(),
    ];
    // (scene, touched segment, the uniform configuration it must match, the one it must not)
    for (name, k, uniform, other) in [("single-seg3", 3, 2, 1), ("localize-seg2", 2, 1, 2)] {
        let scene = Catalogue::Embedded.load(name).unwrap();
        let t = run_methods(&scene, &methods, 0, 1, &mut NoObserver).unwrap();
        // The segment's own answer: its disk, force and posterior given a contact on it (the
        // arm's posterior, which the answer is joined to, weighs every segment's scales).
        let loc = |m: usize| {
            t.methods[m].results.segments[k - 1]
                .localization
                .clone()
                .map(|l| {
                    let share: f64 = l.posterior.iter().sum();
                    let given: Vec<f64> = l.posterior.iter().map(|p| p / share).collect();
                    (l.disk, l.force_n, l.available_s, given)
                })
        };
        let same = |a: usize, b: usize| match (loc(a), loc(b)) {
            (Some(x), Some(y)) => {
                (x.0, x.1, x.2) == (y.0, y.1, y.2)
                    && x.3.iter().zip(&y.3).all(|(p, q)| (p - q).abs() < 1e-12)
            }
            _ => false,
        };
        assert!(loc(0).is_some(), "{name}: segment {k} localized");
        assert!(
            same(0, uniform),
            "{name}: segment {k} takes its own scales: {:?} against {:?}",
            loc(0),
            loc(uniform)
        );
        assert!(
            !same(uniform, other),
            "{name}: the two uniform configurations must differ on segment {k} to tell"
        );
    }
}

/// The temperature only reshapes the disk posterior: each segment's posterior is the untempered
/// one to the power 1/T, renormalized to the same share beside "no contact", and the answered
/// disk stays.
#[test]
fn its_temperature_sharpens_the_disk_posterior_and_keeps_the_answer() {
    let methods = [
        MethodConfig::parse("beam").unwrap(),
        MethodConfig::parse("beam:temperature=1").unwrap(),
    ];
    let mut compared = Vec::new();
    for (name, k, temperature) in [("localize-seg1", 1, 0.25), ("single-seg2", 2, 0.7)] {
        let scene = Catalogue::Embedded.load(name).unwrap();
        let t = run_methods(&scene, &methods, 0, 1, &mut NoObserver).unwrap();
        let loc = |m: usize| t.methods[m].results.segments[k - 1].localization.clone();
        let (Some(tempered), Some(plain)) = (loc(0), loc(1)) else {
            assert_eq!(loc(0).is_some(), loc(1).is_some(), "segment {k}");
            continue;
        };
        assert_eq!(tempered.disk, plain.disk, "segment {k}");
        assert_eq!(tempered.no_contact, plain.no_contact, "segment {k}");
        let share = 1.0 - plain.no_contact.unwrap();
        if share < 1e-9 {
            // Certainly no contact of its own: nothing left to reshape.
            assert!(tempered.posterior.iter().all(|p| *p < 1e-9), "segment {k}");
            continue;
        }
        let powered: Vec<f64> = plain
            .posterior
            .iter()
            .map(|p| (p / share).powf(1.0 / temperature))
            .collect();
        let total: f64 = powered.iter().sum();
        for (got, p) in tempered.posterior.iter().zip(&powered) {
            assert!(
                (got - p / total * share).abs() < 1e-9,
                "segment {k}: {:?} against {:?}",
                tempered.posterior,
                plain.posterior
            );
        }
        compared.push(k);
    }
    assert_eq!(
        compared,
        [1, 2],
        "the touched segments localize with a contact's share"
    );
}

/// The simulator is the check of the model, never its input: with the force fitted at the
/// pinned disk from the simulator's true end pose (the paper's quintic into a rod), the model's
/// intermediate disks are where the simulator's are, to a fraction of the constant-curvature
/// arc's error (docs/methods.md, "`beam`"; `examples/pinned_beam.rs` prints the table).
#[test]
fn on_a_pinned_disk_its_shape_is_the_simulators() {
    let robot = robot();
    let t0 = 2.5;
    let traj = QuinticTrajectory::paper(robot.segments.len(), t0);
    let psi_of = |t: f64| traj.at(t).0;
    let scales = FitScales {
        position_m: 0.2e-3,
        angle_rad: 0.2f64.to_radians(),
        bend_rad: 1f64.to_radians(),
        force_n: 1.0,
    };
    for (k, j) in [(2, 4), (3, 3)] {
        let rod = hit_rod(&robot, &psi_of, k, j, t0 + 2.0, 0.003, 0.06, "rod");
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        sim.add_obstacle(&rod).unwrap();
        let mut contact_s = None;
        while sim.t_s() < t0 + 4.0 {
            sim.set_command(&psi_of(sim.t_s())).unwrap();
            sim.step().unwrap();
            contact_s = contact_s.or(sim.first_contact_s()[k - 1]);
            if contact_s.is_some_and(|tc| sim.t_s() >= tc + 0.2) {
                break;
            }
        }
        assert!(
            contact_s.is_some(),
            "segment {k}: the rod at disk {j} is touched"
        );
        let s = sim.snapshot();
        let seg = &robot.segments[k - 1];
        let n = seg.disks;
        let beam = BeamSegment::of(seg);
        let base = s.disks[k - 1][0];
        let end_in_b = base.inverse() * s.disks[k - 1][n];
        let bend = Bend::of_psi(psi_of(s.t_s)[k - 1]);
        let err_mm = |shape: &axode::kinematics::BeamShape| {
            (1..n)
                .map(|d| {
                    let truth = (base.inverse() * s.disks[k - 1][d]).translation.vector;
                    (shape.disks_in_b[d].translation.vector - truth).norm()
                })
                .fold(0.0, f64::max)
                * 1e3
        };
        let fit = beam.fit_point_load(&end_in_b, bend, Some(j), &scales);
        let pinned = err_mm(&beam.shape(fit.bend, Some(&load(j, fit.force_in_b))));
        let free = beam.fit_point_load(&end_in_b, bend, None, &scales);
        let arc = err_mm(&beam.shape(free.bend, None));
        println!("segment {k}, disk {j}: beam {pinned:.3} mm, arc {arc:.3} mm");
        assert!(
            pinned < 0.1,
            "segment {k}: beam {pinned:.3} mm off the simulator"
        );
        assert!(
            pinned < arc / 2.0,
            "segment {k}: beam {pinned:.3} mm, arc {arc:.3} mm"
        );
    }
}
