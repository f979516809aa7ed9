//! The `uvlm` command-line program: steady and unsteady solutions, stability
//! derivatives, a run driven by an input time history (the FMU's inputs and outputs),
//! ParaView output and the AVL import (issues 2 and 4).
//!
//! Every failure prints one line `uvlm: <cause>` on stderr and exits with status 1.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use uvlm::error::{Error, Result};

#[derive(Parser)]
#[command(
    name = "uvlm",
    version,
    about = "Unsteady vortex-lattice aerodynamics (ABSOLUT method)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Convert an AVL geometry file into the aircraft TOML format.
    ImportAvl {
        /// The .avl file.
        file: PathBuf,
        /// The aircraft file to write.
        #[arg(long)]
        output: PathBuf,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("uvlm: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::ImportAvl { file, output } => import_avl(&file, &output),
    }
}

fn import_avl(file: &std::path::Path, output: &std::path::Path) -> Result<()> {
    let out_dir = output.parent().unwrap_or(std::path::Path::new(""));
    let conversion = uvlm::avl::convert_file(file, out_dir)?;
    for w in &conversion.warnings {
        eprintln!("uvlm: warning: {w}");
    }
    std::fs::write(output, &conversion.toml)
        .map_err(|e| Error::Other(format!("cannot write {}: {e}", output.display())))
}
