//! The pre-roll: from straight to ψ(0), settled, before a scenario's clock starts. It reads
//! only the robot, the physics, ψ(0) and the base's start (obstacles, sensors and faults come
//! after it, and nothing in it is drawn from a seed), so the trials of one scene on a thread
//! share it: the first pre-rolls, the others start from a [`Simulator::fork`] of its end.

use crate::robot::Robot;
use crate::sample::{BaseJoints, Psi};
use crate::scenario::Scenario;
use crate::sim::{SimConfig, SimError, Simulator};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Simulated time before t = 0 in which the robot goes from straight to ψ(0), s.
pub(super) const PREROLL_RAMP_S: f64 = 1.0;
/// Then it holds ψ(0) to settle, s.
pub(super) const PREROLL_HOLD_S: f64 = 0.5;

/// Everything a pre-roll reads.
#[derive(PartialEq)]
struct Key {
    robot: Robot,
    config: SimConfig,
    psi0: Vec<Psi>,
    base0: BaseJoints,
}

thread_local! {
    /// This thread's last pre-roll and the generation it was made in. One is enough: a run's
    /// or a sweep point's trials come one after another on a thread.
    static LAST: RefCell<Option<(u64, Key, Simulator)>> = const { RefCell::new(None) };
}

/// Pre-rolls of an older generation are not used ([`forget_preroll`]).
static GENERATION: AtomicU64 = AtomicU64::new(0);

/// A simulator of `scenario`'s robot under `config`, pre-rolled to ψ(0). Its clock then reads
/// `PREROLL_RAMP_S + PREROLL_HOLD_S` (to the step), where the scenario's time 0 begins.
///
/// # Errors
/// What [`Simulator::new`] and its steps return; a divergence is on the simulator's clock.
///
/// A pre-roll that `stop` cuts short (Ctrl-C) is returned as it stands and not kept: the trial's
/// loop, which reads the same flag, then ends at once.
pub(super) fn prerolled(
    scenario: &Scenario,
    config: SimConfig,
    stop: &AtomicBool,
) -> Result<Simulator, SimError> {
    let key = Key {
        robot: scenario.robot.clone(),
        config,
        psi0: scenario.trajectory.at(0.0).0,
        base0: scenario.base_path.at(0.0).0,
    };
    let generation = GENERATION.load(Ordering::Relaxed);
    let hit = LAST.with_borrow(|last| match last {
        Some((g, k, sim)) if *g == generation && *k == key => Some(sim.fork()),
        _ => None,
    });
    if let Some(sim) = hit {
        return Ok(sim);
    }
    let mut sim = Simulator::new(&key.robot, key.config.clone())?;
    if preroll(&mut sim, &key.psi0, &key.base0, stop)? {
        LAST.set(Some((generation, key, sim.fork())));
    }
    Ok(sim)
}

/// Drives `sim` from straight to `psi0` and holds it there; whether it got to the end before
/// `stop` was set.
fn preroll(
    sim: &mut Simulator,
    psi0: &[Psi],
    base0: &BaseJoints,
    stop: &AtomicBool,
) -> Result<bool, SimError> {
    let dt_s = sim.config().dt_s;
    // The base stands where the scene starts it (the straight robot is inserted and rolled
    // there before it bends).
    sim.set_base(base0)?;
    while sim.t_s() < PREROLL_RAMP_S + PREROLL_HOLD_S - 0.5 * dt_s {
        if stop.load(Ordering::Relaxed) {
            return Ok(false);
        }
        let now = crate::kinematics::preroll_psi(psi0, sim.t_s(), PREROLL_RAMP_S);
        sim.set_command(&now)?;
        sim.step()?;
    }
    Ok(true)
}

/// Makes every thread's next trial pre-roll afresh, as the first trial of a process does:
/// for benches of one trial and tests that compare a shared pre-roll with a trial's own.
pub fn forget_preroll() {
    GENERATION.fetch_add(1, Ordering::Relaxed);
}
