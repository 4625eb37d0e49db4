//! `cargo xtask push-sweep`. Not implemented yet: tracked in the robustness issue.

use std::process::ExitCode;

/// Arguments (to be defined with the command).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Arguments of the command, unused until it is implemented.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    rest: Vec<String>,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let _ = args.rest;
    crate::bad_input("`push-sweep` is not implemented yet (the robustness issue)")
}
