use super::*;
use crate::kinematics::jacobian_q_psi;

fn robot(name: &str) -> Robot {
    Robot::load(format!("scenes/robots/{name}.toml").as_ref()).expect("shipped robot")
}

fn with_mu(mut robot: Robot, mu: f64) -> Robot {
    for s in &mut robot.segments {
        s.actuation.line_friction = mu;
        s.actuation.line_viscous_n_s_m = 0.0;
    }
    robot
}

fn bent(n: usize) -> Vec<Psi> {
    (0..n)
        .map(|k| Psi {
            theta_l: THETA_0 - 0.5 - 0.2 * k as f64,
            delta: 0.3 + 1.1 * k as f64,
        })
        .collect()
}

fn still(n: usize) -> Vec<PsiDot> {
    vec![PsiDot::default(); n]
}

fn lines(robot: &Robot) -> usize {
    robot.segments.iter().map(|s| s.actuation.count).sum()
}

/// Without friction every piece carries the unit's tension, and the pieces' virtual work is
/// eq 16's J_qψᵀτ, whether the line crosses the proximal segments in the tube (bajo2012) or in
/// their holes (DESectBot): the per-segment lengths here against the coupling matrix there.
#[test]
fn frictionless_lines_give_the_jacobian_transpose() {
    for name in ["bajo2012", "desectbot"] {
        let robot = with_mu(robot(name), 0.0);
        let psi = bent(robot.n_segments());
        let tension: Vec<f64> = (0..lines(&robot)).map(|a| 1.0 + 0.7 * a as f64).collect();
        let mut lf = CapstanLines::new(&robot, 5e-5);
        lf.slide_to(&robot, &psi);
        let g = lf.generalized_force(&robot, &psi, &still(robot.n_segments()), &tension);
        let want = jacobian_q_psi(&robot, &psi).transpose() * DVector::from_vec(tension);
        assert!(
            (&g - &want).norm() < 1e-12 * want.norm(),
            "{name}: {g} vs {want}"
        );
    }
}

/// The capstan law in closed form: a line of segment 1 pulled in far beyond the presliding
/// length wraps α/2 into its first piece and α at each disk, so its pieces carry
/// T0·exp(−μ(α/2 + (p − 1)α)); the segment's columns see their mean. Paid out, the exponent's
/// sign turns. A segment-2 line first loses N_1·α_1 in the tube.
#[test]
fn pulled_in_and_paid_out_lines_follow_the_capstan_law() {
    let mu = 0.2;
    let robot = with_mu(robot("bajo2012"), mu);
    let n = robot.n_segments();
    let mut psi = vec![
        Psi {
            theta_l: THETA_0,
            delta: 0.0
        };
        n
    ];
    // A presliding length small against the distal bends' sliding, so every state saturates.
    let mut lf = CapstanLines::new(&robot, 1e-7);
    lf.slide_to(&robot, &psi);
    // Bend segments 1 and 2 towards line 0 of each (δ = −φ_0): line 0 shortens, is pulled in.
    for step in 1..=200 {
        for (p, seg) in psi.iter_mut().zip(&robot.segments).take(2) {
            *p = Psi {
                theta_l: THETA_0 - 0.8 * step as f64 / 200.0,
                delta: -seg.actuation.angle_rad(0),
            };
        }
        lf.slide_to(&robot, &psi);
    }
    let mean_factor = |psi: &[Psi], seg: usize, tube: f64, sign: f64| {
        let s = &robot.segments[seg];
        let alpha = (THETA_0 - psi[seg].theta_l) / s.disks as f64;
        (1..=s.disks)
            .map(|p| (-sign * mu * (tube + alpha / 2.0 + (p - 1) as f64 * alpha)).exp())
            .sum::<f64>()
            / s.disks as f64
    };
    let alpha_1 = (THETA_0 - psi[0].theta_l) / robot.segments[0].disks as f64;
    let tube_1 = robot.segments[0].disks as f64 * alpha_1;
    let row_of = |seg: usize| {
        robot.segments[..seg]
            .iter()
            .map(|s| s.actuation.count)
            .sum::<usize>()
    };
    let j = jacobian_q_psi(&robot, &psi);
    let check = |lf: &CapstanLines, line: usize, seg: usize, want: f64| {
        let mut tension = vec![0.0; lines(&robot)];
        tension[line] = 3.0;
        let g = lf.generalized_force(&robot, &psi, &still(n), &tension);
        let got = g[2 * seg] / (3.0 * j[(line, 2 * seg)]);
        assert!((got - want).abs() < 1e-6, "line {line}: {got} vs {want}");
    };
    check(&lf, row_of(0), 0, mean_factor(&psi, 0, 0.0, 1.0));
    check(&lf, row_of(1), 1, mean_factor(&psi, 1, tube_1, 1.0));
    // Straighten back a long way: line 0 is now paid out.
    for step in (100..200).rev() {
        for p in psi.iter_mut().take(2) {
            p.theta_l = THETA_0 - 0.8 * step as f64 / 200.0;
        }
        lf.slide_to(&robot, &psi);
    }
    let j = jacobian_q_psi(&robot, &psi);
    let mut tension = vec![0.0; lines(&robot)];
    tension[0] = 3.0;
    let g = lf.generalized_force(&robot, &psi, &still(n), &tension);
    let got = g[0] / (3.0 * j[(0, 0)]);
    assert!(
        (got - mean_factor(&psi, 0, 0.0, -1.0)).abs() < 1e-6,
        "{got}"
    );
}

/// Dahl's state follows the sliding distance: a reversal much shorter than the presliding
/// length leaves the friction almost as it was, one much longer turns it.
#[test]
fn a_short_reversal_keeps_the_friction_a_long_one_turns_it() {
    let robot = with_mu(robot("bajo2012"), 0.15);
    let n = robot.n_segments();
    let x_s = 5e-5;
    let at = |theta: f64| -> Vec<Psi> {
        let mut psi = vec![
            Psi {
                theta_l: THETA_0,
                delta: 0.0
            };
            n
        ];
        psi[0] = Psi {
            theta_l: theta,
            delta: -robot.segments[0].actuation.angle_rad(0),
        };
        psi
    };
    let factor = |lf: &CapstanLines, psi: &[Psi]| {
        let mut tension = vec![0.0; lines(&robot)];
        tension[0] = 1.0;
        let g = lf.generalized_force(&robot, psi, &still(n), &tension);
        g[0] / jacobian_q_psi(&robot, psi)[(0, 0)]
    };
    let r = robot.segments[0].actuation.pitch_radius_m;
    let mut lf = CapstanLines::new(&robot, x_s);
    let theta = THETA_0 - 0.6;
    lf.slide_to(&robot, &at(theta));
    let pulled = factor(&lf, &at(theta));
    assert!(pulled < 1.0);
    // Back by a line length of x_s / 100, then by 20 x_s.
    let small = theta + 0.01 * x_s / r;
    lf.slide_to(&robot, &at(small));
    let after_small = factor(&lf, &at(small));
    assert!(
        (after_small - pulled).abs() < 0.02 * (1.0 - pulled),
        "{after_small} {pulled}"
    );
    let large = theta + 20.0 * x_s / r;
    lf.slide_to(&robot, &at(large));
    assert!(factor(&lf, &at(large)) > 1.0);
}

/// A pull-only tendon cannot push, and the commanded sliding speed drags a viscous line:
/// pulled in at v through every bend of segment 1, each piece carries c·v less than the one
/// before it.
#[test]
fn tendons_go_slack_and_viscous_drag_follows_the_command() {
    let robot = with_mu(robot("desectbot"), 0.0);
    let psi = bent(robot.n_segments());
    let mut lf = CapstanLines::new(&robot, 5e-5);
    lf.slide_to(&robot, &psi);
    let g = lf.generalized_force(&robot, &psi, &still(2), &vec![-5.0; lines(&robot)]);
    assert!(g.norm() == 0.0, "{g}");

    let mut robot = robot;
    robot.segments[0].actuation.line_viscous_n_s_m = 0.5;
    let lf = CapstanLines::new(&robot, 5e-5);
    let mut psi_dot = still(2);
    psi_dot[0].theta_l_dot = -0.1;
    let j = jacobian_q_psi(&robot, &psi);
    let n1 = robot.segments[0].disks;
    let mut tension = vec![0.0; lines(&robot)];
    tension[0] = 20.0;
    let g = lf.generalized_force(&robot, &psi, &psi_dot, &tension);
    // Each of segment 1's lines (an idle one too: paid out, the chain drags it) slides at its
    // q̇; bend b lies before the piece whose line beyond it changes by (N − b + 1)/N of q̇, and
    // F_out = F_in − c·v_b with v_b = −(that share of q̇), pulled in > 0.
    let c = 0.5;
    let mut want = DVector::zeros(4);
    for a in 0..robot.segments[0].actuation.count {
        let q_dot = j[(a, 0)] * psi_dot[0].theta_l_dot + j[(a, 1)] * psi_dot[0].delta_dot;
        let mut f: f64 = tension[a];
        let mut mean = 0.0;
        for b in 1..=n1 {
            f = (f + c * (n1 - b + 1) as f64 / n1 as f64 * q_dot).max(0.0);
            mean += f / n1 as f64;
        }
        for col in 0..4 {
            want[col] += mean * j[(a, col)];
        }
    }
    assert!((&g - &want).norm() < 1e-12 * want.norm(), "{g} vs {want}");
}
