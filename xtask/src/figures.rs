//! `cargo xtask figures`: the paper's figures as PNG in `docs/figures/`.
//!
//! Each level contributes its own figures from its own module: Section 3 (`planner`), Section 4 (`com_mid`).

use std::path::PathBuf;
use std::process::ExitCode;

mod com_mid;
mod planner;

/// Arguments of `cargo xtask figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "docs/figures")]
    out: PathBuf,
}

/// Writes every figure; fails with exit code 2 at the first figure that cannot be made.
pub fn run(args: Args) -> ExitCode {
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        return crate::bad_input(format!("cannot create {}: {e}", args.out.display()));
    }
    for (section, result) in [
        ("Section 3", planner::write_all(&args.out)),
        ("Section 4", com_mid::write_all(&args.out)),
    ] {
        match result {
            Ok(files) => {
                for f in files {
                    println!("{section}: wrote {}", f.display());
                }
            }
            Err(e) => return crate::bad_input(format!("{section} figures: {e}")),
        }
    }
    ExitCode::SUCCESS
}
