//! `cargo xtask roa`. Not implemented yet: tracked in the com-mid issue.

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
    crate::bad_input("`roa` is not implemented yet (the com-mid issue)")
}
