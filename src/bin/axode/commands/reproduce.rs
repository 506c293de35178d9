//! `axode reproduce`: the paper's Section VIII beside the simulator.

use anyhow::Result;

use crate::args::ReproduceArgs;

pub fn reproduce(args: ReproduceArgs) -> Result<()> {
    axode::results::check_dir_writable(&args.out)?;
    let options = axode::reproduce::Options {
        out_dir: args.out.clone(),
        scenes: args.scenes.catalogue(),
        trials: args.trials.map(|t| t as usize),
        tiered: !args.open_loop_only,
        kastner_wall: !args.no_kastner_wall,
        desectbot: !args.no_desectbot,
        progress: true,
        stop: Some(crate::interrupt::on_ctrl_c()?),
    };
    let summary = axode::reproduce::reproduce(&options)?;
    println!(
        "report written to {} ({} runs, {} images)",
        args.out.join("report.md").display(),
        summary.runs,
        summary.images.len()
    );
    Ok(())
}
