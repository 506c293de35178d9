//! Free-motion scales of `tip-twist` (src/method/tip_twist.rs, `CALIBRATION`): runs a scene
//! (its obstacles taken out) on calibration seeds at several trajectory speeds with the score
//! uncalibrated: the largest linear (m/s) and angular (rad/s) residual of the tip while it is
//! commanded still (the noise floor), then the share of the model's speed that free motion adds
//! on top (the slope), by bisection.
//!
//! `cargo run --release --no-default-features --example calibrate_tip_twist -- [SCENE]
//! [FIRST_SEED LAST_SEED]` (defaults: desectbot-free 101 130; speeds 0.5, 1, 2). The seeds must
//! be ones no reported figure uses.

use axode::method::MethodConfig;
use axode::run::run_trials_with;
use axode::scenario::Catalogue;
use axode::sweep::GridPoint;

const SPEEDS: [&str; 3] = ["0.5", "1", "2"];
const COMPONENTS: [&str; 2] = ["linear", "angular"];

/// The largest score of `method` over the scene at every speed, seeds `first..=last`: over all
/// records, or (`still`) only where the model's tip does not move.
fn largest(
    base: &axode::scenario::Scenario,
    method: &str,
    first: u64,
    last: u64,
    still: bool,
) -> anyhow::Result<f64> {
    let methods = vec![MethodConfig::parse(method)?];
    let mut max = 0.0f64;
    for speed in SPEEDS {
        let point = GridPoint::parse_assignments(&[format!("speed={speed}")])
            .map_err(anyhow::Error::msg)?;
        let mut scenario = point.apply(base)?;
        // Free motion by definition: whatever the scene's obstacles, none here.
        scenario.obstacles.clear();
        let trials = run_trials_with(
            &scenario,
            &methods,
            first,
            0..(last - first + 1) as usize,
            true,
        )?;
        for t in &trials {
            for r in t.mu.iter().flatten() {
                if still && r.step.omega_model_rad_s > 1e-9 {
                    continue;
                }
                if let Some(v) = r.step.score {
                    max = max.max(v);
                }
            }
        }
    }
    Ok(max)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().map_or("desectbot-free", String::as_str);
    let first: u64 = args.get(1).map_or(Ok(101), |s| s.parse())?;
    let last: u64 = args.get(2).map_or(Ok(130), |s| s.parse())?;
    let base = Catalogue::Embedded.load(scene)?;
    let raw = |c: &str| format!("tip-twist:component={c},calibrated=false,level=1e12");
    let noise = [
        largest(&base, &raw(COMPONENTS[0]), first, last, true)?,
        largest(&base, &raw(COMPONENTS[1]), first, last, true)?,
    ];
    // The largest score against `noise + slope·‖model‖` falls as the slope grows: the slope at
    // which it is 1 is the free-motion envelope, found by bisection.
    let mut slope = [0.0; 2];
    for (i, c) in COMPONENTS.iter().enumerate() {
        let method = |s: f64| {
            format!(
                "{},noise_mm_s={},noise_deg_s={},slope_linear={s},slope_angular={s}",
                raw(c),
                noise[0] * 1e3,
                noise[1].to_degrees()
            )
        };
        let (mut lo, mut hi) = (0.0, 32.0);
        if largest(&base, &method(lo), first, last, false)? > 1.0 {
            for _ in 0..12 {
                let mid = 0.5 * (lo + hi);
                if largest(&base, &method(mid), first, last, false)? > 1.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            slope[i] = hi;
        }
    }
    println!(
        "# {scene}, seeds {first}..{last}, speeds {}: examples/calibrate_tip_twist.rs",
        SPEEDS.join("/")
    );
    println!(
        "noise_m_s: {:.4e}, noise_rad_s: {:.4e}, slope_linear: {:.4}, slope_angular: {:.4}",
        noise[0], noise[1], slope[0], slope[1]
    );
    Ok(())
}
