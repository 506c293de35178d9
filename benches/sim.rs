//! Simulated seconds per wall second for the paper's robot at the default step, free and with a
//! rod stopping disk 4 of segment 2. Run with `cargo bench --bench sim`.
//!
//! Each iteration simulates 1 s (the paper's quintic, from a fresh simulator); criterion's time
//! per iteration t gives the speed 1 s / t (× real time).

use axode::robot::Robot;
use axode::sim::{hit_rod, SimConfig, Simulator};
use axode::synth::QuinticTrajectory;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::path::Path;
use std::time::Duration;

fn robot() -> Robot {
    Robot::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/robots/bajo2012.toml"))
        .expect("bajo2012 loads")
}

fn bench(c: &mut Criterion) {
    let robot = robot();
    let traj = QuinticTrajectory::paper(3, 0.0);
    let psi_of = |t: f64| traj.at(t).0;
    let mut group = c.benchmark_group("sim_one_second");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for dt_s in [0.002, SimConfig::default().dt_s] {
        for contact in [false, true] {
            let name = format!(
                "{}_dt_{}ms",
                if contact { "contact" } else { "free" },
                dt_s * 1e3
            );
            group.bench_function(name, |b| {
                b.iter_batched(
                    || {
                        let mut sim = Simulator::new(
                            &robot,
                            SimConfig {
                                dt_s,
                                ..SimConfig::default()
                            },
                        )
                        .unwrap();
                        if contact {
                            // The rod is met at 2.2 s; simulate the second around it.
                            sim.add_obstacle(&hit_rod(
                                &robot, &psi_of, 2, 4, 2.2, 0.003, 0.06, "rod",
                            ))
                            .unwrap();
                            while sim.t_s() < 2.0 {
                                sim.set_command(&psi_of(sim.t_s())).unwrap();
                                sim.step().unwrap();
                            }
                        }
                        sim
                    },
                    |mut sim| {
                        let end = sim.t_s() + 1.0;
                        while sim.t_s() < end - 1e-9 {
                            sim.set_command(&psi_of(sim.t_s())).unwrap();
                            sim.step().unwrap();
                        }
                        sim
                    },
                    BatchSize::PerIteration,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
