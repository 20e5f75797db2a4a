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

/// The error chain on one line, `outer: cause: root cause`, saying each thing once: a cause
/// whose text the message already holds is left out (library errors print their cause, and
/// the chain lists it again), and a cause that starts with what the message ends with (the
/// file a context names, then the file error) continues the message instead of repeating it.
fn format_error(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        let rest = (1..=text.len())
            .rev()
            .filter(|&n| text.is_char_boundary(n))
            .map(|n| &text[..n])
            .find(|head| out.ends_with(head) && text[head.len()..].starts_with(": "))
            .map_or(text.as_str(), |head| &text[head.len() + 2..]);
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(rest);
    }
    out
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

#[cfg(test)]
mod tests {
    use super::format_error;
    use anyhow::Context;

    #[test]
    fn an_error_chain_says_each_thing_once() {
        // A library error that prints its cause (thiserror `{source}`) under a context that
        // names the same file: the cause and the file each appear once.
        #[derive(Debug)]
        struct FileError {
            path: String,
            source: std::io::Error,
        }
        impl std::fmt::Display for FileError {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}: {}", self.path, self.source)
            }
        }
        impl std::error::Error for FileError {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.source)
            }
        }
        let inner = FileError {
            path: "/tmp/cat.csv".into(),
            source: std::io::Error::other("no redshift column"),
        };
        let e = Err::<(), _>(inner)
            .context("binning /tmp/cat.csv")
            .unwrap_err();
        assert_eq!(format_error(&e), "binning /tmp/cat.csv: no redshift column");
        // Distinct causes are all kept, in order.
        let e = Err::<(), _>(std::io::Error::other("disk full"))
            .context("writing out.fits")
            .context("wlmap simulate")
            .unwrap_err();
        assert_eq!(
            format_error(&e),
            "wlmap simulate: writing out.fits: disk full"
        );
    }
}
