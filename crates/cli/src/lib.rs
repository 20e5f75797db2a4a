//! # wlmap-cli
//!
//! The `wlmap` command line: parses arguments, calls the library crates, prints results.
//! No science lives here. Every failure is reported as a one-line `error: …` message on
//! standard error with a non-zero exit status, and outputs are written atomically (temporary
//! file + rename), so a failed command leaves no partial file behind.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod commands;

/// Weak-lensing mass mapping and cluster detection.
#[derive(Debug, Parser)]
#[command(name = "wlmap", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate the shear of a cluster field (FITS shear file).
    Simulate(commands::simulate::SimulateArgs),
    /// Reconstruct a mass map from a shear file.
    Reconstruct(commands::reconstruct::ReconstructArgs),
    /// List methods and detectors with their parameters.
    Methods(commands::reconstruct::MethodsArgs),
    /// Detect clusters in a reconstructed map (CSV catalogue).
    Detect(commands::detect::DetectArgs),
    /// Find clumps (ClumpFind) in a 2D map or 3D cube (label image, CSV catalogue).
    Clumpfind(commands::clumpfind::ClumpfindArgs),
    /// Run a detection study (or a shard of it).
    Study(commands::study::StudyArgs),
    /// Merge the task files of a study into results.json.
    Merge(commands::study::MergeArgs),
    /// Write the report (tables, figures, report.md) of a merged study.
    Report(commands::study::ReportArgs),
    /// Bin galaxy catalogues to shear files (`wlmap catalog bin`), list their columns.
    Catalog(commands::catalog::CatalogArgs),
    /// COSMOS mass maps, shear-sign test and X-ray cross-match (real data).
    Cosmos(commands::cosmos::CosmosArgs),
    /// GLIMPSE on the example tomographic catalogue, noisy vs noiseless shear.
    GlimpseExample(commands::glimpse_example::GlimpseExampleArgs),
}

/// Runs the command line and maps errors to a one-line message and exit status 1
/// (2 for argument errors, as clap does).
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format_error(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error chain on one line: `outer: cause: root cause`.
fn format_error(e: &anyhow::Error) -> String {
    e.chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ")
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Reconstruct(a) => commands::reconstruct::run(a),
        Command::Methods(a) => commands::reconstruct::run_methods(a),
        Command::Detect(a) => commands::detect::run(a),
        Command::Clumpfind(a) => commands::clumpfind::run(a),
        Command::Study(a) => commands::study::run(a),
        Command::Merge(a) => commands::study::run_merge(a),
        Command::Report(a) => commands::study::run_report(a),
        Command::Catalog(a) => commands::catalog::run(a),
        Command::Cosmos(a) => commands::cosmos::run(a),
        Command::GlimpseExample(a) => commands::glimpse_example::run(a),
    }
}
