use axode::run::{check_trial, run_scenario};
use axode::scenario::Scenario;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let s = Scenario::load(a[0].as_ref()).unwrap();
    let seed: u64 = a.get(1).map_or(s.seed, |x| x.parse().unwrap());
    let t0 = std::time::Instant::now();
    let r = run_scenario(&s, 0, seed).unwrap();
    println!("wall {:.2} s", t0.elapsed().as_secs_f64());
    println!("{}", r.results.to_text());
    println!("truth {:?}\nlatency {:?}", r.ground_truth, r.latency_s);
    println!("{:?}", check_trial(&s, &r));
    if std::env::var("MU").is_ok() {
        for k in 0..3 {
            let recs = &r.mu[k];
            for rec in recs.iter().step_by(20) {
                print!(
                    "{:.2}:{}{:.1} ",
                    rec.step.t_s,
                    if rec.step.gate_open { "*" } else { "" },
                    rec.step.score.unwrap_or(f64::NAN) * 1e3
                );
            }
            println!();
        }
    }
}
#[allow(dead_code)]
fn unused() {}
