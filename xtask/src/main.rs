//! `cargo xtask <command>`: the workflows of the biped locomotion workspace.
//!
//! Run `cargo xtask --help` for the list of commands and `cargo xtask <command> --help` for each one.
//! Exit codes: 0 success, 1 an expectation failed, 2 bad input (one-line error on stderr).
// The doc comments of the commands are their `--help` texts, written for a terminal (`<name>` placeholders,
// units in brackets), not rustdoc pages.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod figures;
mod inspect_model;
mod inspect_robot;
mod monte_carlo;
mod palette;
mod plan;
mod plant_flag;
mod push_sweep;
mod roa;
mod run_scenario;

/// Workflows of the hierarchical biped locomotion workspace.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a closed-loop scenario (scenarios/<name>.toml or a path) and write its logs, plots and report.
    RunScenario(run_scenario::Args),
    /// Print the dynamics of a URDF at a configuration as one JSON object.
    InspectModel(inspect_model::Args),
    /// Plan a walk on a ROS map: A* path, footholds and CoM reference (plan.json, plan.png).
    Plan(plan::Args),
    /// Map the N-regions (regions of attraction, Fig. 10) of a CoM-height controller (roa.json, roa.png).
    Roa(roa::Args),
    /// Reproduce the paper's figures as PNG in docs/figures/.
    Figures(figures::Args),
    /// Find the largest push the closed loop survives per direction and phase (push_sweep.json, polar plot);
    /// with --obstacle, the tallest unknown box it steps onto (obstacle_sweep.json).
    PushSweep(Box<push_sweep::Args>),
    /// Monte-Carlo trials of a scenario's [randomize] table (trials.jsonl, monte_carlo.json, plot);
    /// --shard I/N runs one part, --trial i reruns one trial.
    MonteCarlo(monte_carlo::Args),
    /// Merge the output folders of the shards of one Monte-Carlo batch.
    MonteCarloMerge(monte_carlo::MergeArgs),
    /// Assemble the roa_shard.json files of `roa --shard I/N` runs into roa.json and roa.png.
    RoaMerge(roa::MergeArgs),
    /// Assemble the push_sweep.json files of `push-sweep --shard I/N` runs into one sweep.
    PushSweepMerge(push_sweep::MergeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::RunScenario(args) => run_scenario::run(args),
        Command::InspectModel(args) => inspect_model::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Roa(args) => roa::run(args),
        Command::Figures(args) => figures::run(args),
        Command::PushSweep(args) => push_sweep::run(*args),
        Command::MonteCarlo(args) => monte_carlo::run(args),
        Command::MonteCarloMerge(args) => monte_carlo::merge(args),
        Command::RoaMerge(args) => roa::merge(args),
        Command::PushSweepMerge(args) => push_sweep::merge(args),
    }
}

/// Prints a one-line error and returns exit code 2 (bad input).
fn bad_input(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}
