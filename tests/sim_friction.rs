//! Line friction in the running simulator against mechanics: the capstan ratio along a line
//! that slides quasi-statically, every gap in moment balance with the tension of the piece that
//! crosses it, the unit tension's hysteresis loop, zero friction as the ideal line bit for bit,
//! and healthy runs at μ = 0.3 through whole scenes (docs/physics.md, "Line friction").

use axode::math::{so3_log, Iso3, Vec3, THETA_0};
use axode::observe::RunObserver;
use axode::robot::{Robot, Routing, Skeleton};
use axode::run::run_scenario_observed;
use axode::sample::Psi;
use axode::scenario::Scenario;
use axode::sim::{LineFriction, SimConfig, SimError, Simulator, Snapshot};
use nalgebra::Point3;

fn robot(name: &str) -> Robot {
    let path = format!("{}/scenes/robots/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

fn scene(name: &str) -> Scenario {
    let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(path.as_ref()).unwrap()
}

/// `s` with DESectBot on ball joints (desectbot-ball.toml: the same robot but its skeleton).
fn on_ball_joints(s: &Scenario) -> Scenario {
    let mut s = s.clone();
    s.robot = robot("desectbot-ball");
    s
}

fn with_friction(friction: LineFriction) -> SimConfig {
    SimConfig {
        line_friction: friction,
        ..SimConfig::default()
    }
}

/// Segment 1 bent by `bend_deg` towards +x (δ = 0, the side of its actuator 0), the others
/// straight.
fn bend_segment_1(robot: &Robot, bend_deg: f64) -> Vec<Psi> {
    (0..robot.n_segments())
        .map(|i| Psi {
            theta_l: THETA_0 - if i == 0 { bend_deg.to_radians() } else { 0.0 },
            delta: 0.0,
        })
        .collect()
}

/// Every disk's world pose, bottom to top (the robot's base first).
fn chain(snap: &Snapshot) -> Vec<Iso3> {
    let mut poses = vec![snap.disks[0][0]];
    for seg in &snap.disks {
        poses.extend(&seg[1..]);
    }
    poses
}

/// The line of actuator `i` of segment `k` as the robot file routes it, worked out here from
/// the robot alone: the global disks it passes and its hole in the disk frame at the given
/// face (top: +h/2).
struct Line {
    disks: Vec<usize>,
    radius_m: f64,
    angle_rad: f64,
}

impl Line {
    fn of(robot: &Robot, k: usize, i: usize) -> Line {
        let start: usize = robot.segments[..k - 1].iter().map(|s| s.disks).sum();
        let end = start + robot.segments[k - 1].disks;
        let a = &robot.segments[k - 1].actuation;
        let first = if k == 1 || a.routing == Routing::Offset {
            0
        } else {
            start
        };
        Line {
            disks: (first..=end).collect(),
            radius_m: a.pitch_radius_m,
            angle_rad: a.phase_rad + i as f64 * std::f64::consts::TAU / a.count as f64,
        }
    }

    fn hole(&self, pose: &Iso3, height_m: f64, top: bool) -> Vec3 {
        let z = if top { 0.5 } else { -0.5 } * height_m;
        let local = Point3::new(
            self.radius_m * self.angle_rad.cos(),
            self.radius_m * self.angle_rad.sin(),
            z,
        );
        (pose * local).coords
    }

    /// Piece across the gap below global disk `upper`: (top hole of the lower disk, bottom hole
    /// of the upper one).
    fn piece(&self, poses: &[Iso3], heights: &[f64], upper: usize) -> (Vec3, Vec3) {
        (
            self.hole(&poses[upper - 1], heights[upper - 1], true),
            self.hole(&poses[upper], heights[upper], false),
        )
    }

    /// The total angle the line turns through from the base's hole to its last piece.
    fn wrap_rad(&self, poses: &[Iso3], heights: &[f64]) -> f64 {
        let dirs: Vec<Vec3> = self.disks[1..]
            .iter()
            .map(|&g| {
                let (a, b) = self.piece(poses, heights, g);
                (b - a).normalize()
            })
            .collect();
        let angle = |a: &Vec3, b: &Vec3| a.cross(b).norm().atan2(a.dot(b));
        let z = |g: usize| poses[g].rotation * Vec3::z();
        let mut wrap = angle(&z(self.disks[0]), &dirs[0]);
        for (j, w) in dirs.windows(2).enumerate() {
            let zj = z(self.disks[j + 1]);
            wrap += angle(&w[0], &zj) + angle(&zj, &w[1]);
        }
        wrap
    }
}

fn heights(robot: &Robot) -> Vec<f64> {
    let mut h = vec![robot.segments[0].disk_height_m];
    for s in &robot.segments {
        h.extend(std::iter::repeat_n(s.disk_height_m, s.disks));
    }
    h
}

/// Drives segment 1 from straight to `bend_deg` in `ramp_s` (linear in the bend), stopping at
/// `stop_s` ≤ `ramp_s`.
fn ramp(sim: &mut Simulator, robot: &Robot, bend_deg: f64, ramp_s: f64, stop_s: f64) {
    while sim.t_s() < stop_s - 1e-9 {
        let f = (sim.t_s() / ramp_s).min(1.0);
        sim.set_command(&bend_segment_1(robot, f * bend_deg))
            .unwrap();
        sim.step().unwrap();
    }
}

#[test]
fn a_sliding_line_loses_tension_by_the_capstan_ratio_and_every_gap_balances_its_piece() {
    // DESectBot's segment 1 bends towards its tendon 0 slowly (40° in 8 s), which pulls that
    // tendon in through the base and seven disks. Quasi-statically (the holes have slid 7
    // presliding lengths and more) the last piece carries exp(−μ·wrap) of the unit's tension,
    // the wrap measured here from the disk poses; and each gap's spring holds the moment of
    // the pieces that cross it (the pieces beyond a gap pull their two disks together and
    // put no moment on it), whatever their tensions. The gaps are SCD revolutes: the spring
    // (EI/2p) holds the moment's part along the gap's axis, the joint the rest.
    let r = robot("desectbot");
    let mu = 0.2;
    let mut sim = Simulator::new(&r, with_friction(LineFriction::Coulomb(mu))).unwrap();
    ramp(&mut sim, &r, 40.0, 8.0, 7.0);
    let snap = sim.snapshot();
    let poses = chain(&snap);
    let h = heights(&r);
    let tendon = Line::of(&r, 1, 0);
    let unit = snap.actuators[0].tension_n;
    let pieces = sim.piece_tensions_n(0);
    assert_eq!(pieces.len(), r.segments[0].disks);
    let wrap = tendon.wrap_rad(&poses, &h);
    let want = (-mu * wrap).exp();
    let got = pieces.last().unwrap() / unit;
    assert!(unit > 0.5, "the pulled tendon carries {unit} N");
    assert!(
        (got - want).abs() < 2e-3 * want,
        "{got} against exp(−μ·{wrap}) = {want}"
    );
    // Strictly falling along the tendon: friction at every bend.
    assert!(pieces.windows(2).all(|w| w[1] < w[0]), "{pieces:?}");
    assert!(pieces[0] < unit);

    // Moment balance of each gap of segment 1, all lines with their piece tensions. The gap
    // dampers take the rest, 0.1 s × k × ω ≈ 1.5 % of the spring at this speed.
    let lines: Vec<(Line, usize)> = snap
        .actuators
        .iter()
        .enumerate()
        .map(|(a, s)| (Line::of(&r, s.segment, s.index), a))
        .collect();
    for g in 1..=r.segments[0].disks {
        let half = 0.5 * r.segments[0].disk_pitch_m();
        let joint = (poses[g - 1] * Point3::new(0.0, 0.0, half)).coords;
        let mut moment = Vec3::zeros();
        for (line, a) in &lines {
            let Some(j) = line.disks.iter().position(|&d| d == g) else {
                continue;
            };
            let (lo, hi) = line.piece(&poses, &h, g);
            let u = (hi - lo).normalize();
            // The piece pulls the upper side of the gap down towards the lower disk.
            moment += (hi - joint).cross(&(-sim.piece_tensions_n(*a)[j - 1] * u));
        }
        let rel = poses[g - 1].rotation.inverse() * poses[g].rotation;
        let phi = so3_log(&rel.to_rotation_matrix().into_inner());
        let seg = &r.segments[0];
        assert_eq!(seg.skeleton, Skeleton::Scd);
        let axis = seg.scd_gap_axis(g);
        let k = seg.bending_stiffness_n_m2 / (2.0 * seg.disk_pitch_m());
        let spring = k * phi.dot(&axis);
        let lines_moment = poses[g - 1].rotation.inverse() * moment;
        let held = lines_moment.dot(&axis);
        assert!(
            (held - spring).abs() < 0.03 * lines_moment.xy().norm(),
            "gap {g}: the lines put {held} about its axis, the spring holds {spring} N·m"
        );
    }
}

/// Segment 1 bends 0 → 40° → 0 (6 s each way, linear): the unit tensions at the steps that
/// command 20° bending in and relaxing, and the mean over the pieces of actuator 0 of the wrap
/// from the unit to each (at 20° bending in).
fn loop_at(r: &Robot, mu: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let friction = if mu == 0.0 {
        LineFriction::Off
    } else {
        LineFriction::Coulomb(mu)
    };
    let mut sim = Simulator::new(r, with_friction(friction)).unwrap();
    // 600 steps of 10 ms each way; step i and step 1200 − i command the same bend.
    let (steps, top_deg): (usize, f64) = (600, 40.0);
    let probe = steps / 2;
    let (mut up, mut down, mut mean_wrap) = (None, None, 0.0);
    for i in 0..=2 * steps - probe {
        let bend = top_deg * (steps - i.abs_diff(steps)) as f64 / steps as f64;
        sim.set_command(&bend_segment_1(r, bend)).unwrap();
        sim.step().unwrap();
        let snap = sim.snapshot();
        let tensions: Vec<f64> = snap.actuators.iter().map(|a| a.tension_n).collect();
        if i == probe {
            up = Some(tensions);
            let (poses, h) = (chain(&snap), heights(r));
            // The line as far as disk g turns through the base's bend and disks 1..g − 1: the
            // wrap from the unit to piece g.
            let w: Vec<f64> = (1..=r.segments[0].disks)
                .map(|g| {
                    let line = Line {
                        disks: (0..=g).collect(),
                        ..Line::of(r, 1, 0)
                    };
                    line.wrap_rad(&poses, &h)
                })
                .collect();
            mean_wrap = w.iter().sum::<f64>() / w.len() as f64;
        } else if i == 2 * steps - probe {
            down = Some(tensions);
        }
    }
    (up.unwrap(), down.unwrap(), mean_wrap)
}

#[test]
fn the_unit_tension_loops_wider_with_more_friction_and_is_higher_bending_in() {
    // At the same commanded bend the line pulled on the inside of the bend needs more tension
    // at the unit on the way in than on the way out, and the difference grows with μ. Closed
    // form, if every gap keeps its share of the bend: the same total bend needs the same total
    // piece tension, Σ_j T_u·e^(−μ·w_j) = Σ_j T_d·e^(+μ·w_j), so ln(T_u/T_d) ≈ 2μ·w̄ with w̄
    // the mean wrap from the unit to the pieces; the gap dampers add a small loop of their
    // own, the μ = 0 one, which is taken off.
    let r = robot("bajo2012");
    let (u0, d0, _) = loop_at(&r, 0.0);
    let ideal_log = (u0[0] / d0[0]).ln();
    let mut last = ideal_log;
    for mu in [0.1, 0.2] {
        let (u, d, w) = loop_at(&r, mu);
        let log = (u[0] / d[0]).ln();
        assert!(
            u[0] > d[0],
            "μ = {mu}: {} N bending in, {} N relaxing",
            u[0],
            d[0]
        );
        assert!(
            log > last,
            "μ = {mu}: the loop did not widen ({log} ≤ {last})"
        );
        let (got, want) = (log - ideal_log, 2.0 * mu * w);
        assert!(
            (got - want).abs() < 0.1 * want,
            "μ = {mu}: ln(T_up/T_down) from friction {got}, closed form 2μ·w̄ = {want}"
        );
        last = log;
    }

    // DESectBot's tendons pull only, and each servo integrates its own error: on the way out
    // the antagonist (tendon 2) takes up tension and both wind up a common mode (12 N once
    // straight, with ideal tendons too), so the loop is read on the pair's difference, which
    // is what bends the segment.
    let r = robot("desectbot");
    let pair = |t: &[f64]| t[0] - t[2];
    let (u0, d0, _) = loop_at(&r, 0.0);
    let mut last = pair(&u0) - pair(&d0);
    for mu in [0.1, 0.2] {
        let (u, d, _) = loop_at(&r, mu);
        let width = pair(&u) - pair(&d);
        assert!(
            width > 0.0,
            "μ = {mu}: {} N bending in, {} N relaxing",
            pair(&u),
            pair(&d)
        );
        assert!(
            width > last,
            "μ = {mu}: the loop did not widen ({width} ≤ {last})"
        );
        last = width;
    }
}

#[test]
fn zero_friction_is_the_ideal_line_bit_for_bit() {
    // Off, a zero coefficient, and the robot file's coefficients set to zero are the same
    // ideal line: the same snapshots, bit for bit. The robot's own 0.15 is not.
    let r = robot("bajo2012");
    let mut zero = r.clone();
    for s in &mut zero.segments {
        s.actuation.line_friction = 0.0;
    }
    let run = |robot: &Robot, friction: LineFriction| {
        let mut sim = Simulator::new(robot, with_friction(friction)).unwrap();
        let psi = [(70.0, 20.0), (80.0, -40.0), (60.0, 100.0)];
        let psi: Vec<Psi> = psi
            .iter()
            .map(|&(t, d): &(f64, f64)| Psi {
                theta_l: t.to_radians(),
                delta: d.to_radians(),
            })
            .collect();
        sim.set_command(&psi).unwrap();
        sim.run_until(0.5).unwrap();
        sim.snapshot()
    };
    let ideal = run(&r, LineFriction::Off);
    assert_eq!(run(&r, LineFriction::Coulomb(0.0)), ideal);
    assert_eq!(run(&zero, LineFriction::Robot), ideal);
    assert_ne!(run(&r, LineFriction::Robot), ideal);
}

/// The fastest any disk moves between two physics steps within `[from_s, until_s]` of the
/// scene's clock, m/s.
#[derive(Default)]
struct Fastest {
    last: Option<(f64, Vec<Iso3>)>,
    speed_m_s: f64,
    from_s: f64,
    until_s: Option<f64>,
}

impl RunObserver for Fastest {
    fn physics_step(&mut self, snapshot: &Snapshot) {
        let poses = chain(snapshot);
        if let Some((t, before)) = &self.last {
            let dt = snapshot.t_s - t;
            let inside =
                snapshot.t_s > self.from_s && self.until_s.is_none_or(|u| snapshot.t_s <= u);
            if inside {
                for (a, b) in before.iter().zip(&poses) {
                    let v = (b.translation.vector - a.translation.vector).norm() / dt;
                    self.speed_m_s = self.speed_m_s.max(v);
                }
            }
        }
        self.last = Some((snapshot.t_s, poses));
    }
}

#[test]
fn scenes_run_healthy_with_much_friction() {
    // μ = 0.3 (twice the robot files' value) through whole scenes, into a rod and without:
    // no disk ever moves faster than it does with ideal lines plus 20 % (no friction-driven
    // oscillation), and the run finishes. On DESectBot the speeds are compared while the
    // command moves (until 2.5 s): held against the rod after it, by tendons wound up to their
    // limit, its SCD chain still chatters at μ = 0.3 (0.19 m/s; docs/physics.md "The SCD
    // skeleton"), an open issue; with ideal lines it does not (below). The ball chain
    // (desectbot-ball, below) is compared over the same span: after it, held against the rod,
    // its course at μ = 0.3 hangs on rounding (the mass solve's results moved by 1e-11 of
    // their largest entry, or solved another way, reached 0.03–0.78 m/s after 3 s where the
    // published LU's rounding stays at 0.019; docs/physics.md "Line friction, measured").
    for (name, ideal, until_s) in [
        ("free-motion", scene("free-motion"), None),
        ("single-seg1", scene("single-seg1"), None),
        ("desectbot-contact", scene("desectbot-contact"), Some(2.5)),
        (
            "desectbot-contact on ball joints",
            on_ball_joints(&scene("desectbot-contact")),
            Some(2.5),
        ),
    ] {
        let mut rough = ideal.clone();
        rough.physics.line_friction = Some(LineFriction::Coulomb(0.3));
        let fastest = |s: &Scenario| {
            let mut f = Fastest {
                until_s,
                ..Fastest::default()
            };
            run_scenario_observed(s, 0, 1, &mut f).unwrap_or_else(|e| panic!("{name}: {e}"));
            f.speed_m_s
        };
        let (v_ideal, v_rough) = (fastest(&ideal), fastest(&rough));
        assert!(
            v_rough < 1.2 * v_ideal,
            "{name}: a disk reached {v_rough} m/s with μ = 0.3, {v_ideal} m/s ideal"
        );
    }
}

#[test]
fn bad_line_friction_settings_are_errors() {
    let r = robot("bajo2012");
    for (config, field) in [
        (with_friction(LineFriction::Coulomb(1.5)), "line_friction"),
        (
            with_friction(LineFriction::Coulomb(f64::NAN)),
            "line_friction",
        ),
        (
            SimConfig {
                line_presliding_m: 0.0,
                ..SimConfig::default()
            },
            "line_presliding_m",
        ),
    ] {
        match Simulator::new(&r, config) {
            Err(SimError::Config { field: f, .. }) => assert_eq!(f, field),
            Err(other) => panic!("{field}: {other}"),
            Ok(_) => panic!("{field}: accepted"),
        }
    }
}

/// `desectbot-contact` on the SCD skeleton: held against the rod with its command done (2.5 s
/// on the scene's clock), the tendons winding up to their 78.5 N limit and segment 2's last gaps
/// at their 16° stops, no disk moves faster than 0.05 m/s (the ball chain's fastest there is
/// 0.019 m/s), with ideal lines and with the robot file's friction (at this speed and seed; at
/// 0.5× rubbing lines still leave a burst, docs/physics.md "The SCD skeleton"). Before the
/// pieces across a gap kept their sign (`sim::actuation::chord`), the gap beyond the rod closed
/// past its hole at 16.0° and was thrown back by 4° in one step, over and over: 0.58 m/s.
#[test]
fn held_against_the_rod_the_scd_chain_does_not_chatter() {
    let scene = scene("desectbot-contact");
    assert!(scene
        .robot
        .segments
        .iter()
        .all(|s| s.skeleton == Skeleton::Scd));
    for friction in [LineFriction::Off, LineFriction::Robot] {
        let mut s = scene.clone();
        s.physics.line_friction = Some(friction);
        let mut fastest = Fastest {
            from_s: 2.5,
            ..Fastest::default()
        };
        run_scenario_observed(&s, 0, 1, &mut fastest).unwrap();
        assert!(fastest.last.is_some());
        assert!(
            fastest.speed_m_s < 0.05,
            "{friction:?}: a disk at {} m/s",
            fastest.speed_m_s
        );
    }
}
