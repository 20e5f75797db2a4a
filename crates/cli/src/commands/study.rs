//! `wlmap study`, `wlmap merge`, `wlmap report`.

use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;
use wlmap_study::{Progress, RunOptions, Study, StudyConfig, TaskId};

/// Run a detection study (or one shard of it) into a results directory.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Study configuration (TOML).
    #[arg(long, conflicts_with = "preset")]
    config: Option<PathBuf>,
    /// Built-in configuration: quick or paper.
    #[arg(long)]
    preset: Option<String>,
    /// Results directory (created; its parent must exist).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only shard I of N (0-based), e.g. --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Time a few realisations per method and print the projected cost; runs nothing else.
    #[arg(long)]
    estimate: bool,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

fn load(config: &Option<PathBuf>, preset: &Option<String>) -> Result<(StudyConfig, String)> {
    match (config, preset) {
        (Some(p), _) => Ok((StudyConfig::from_file(p)?, p.display().to_string())),
        (None, Some(n)) => Ok((StudyConfig::preset(n)?, format!("preset {n}"))),
        (None, None) => bail!("give --config FILE or --preset quick|paper"),
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .with_context(|| format!("--shard {s}: expected I/N"))?;
    let i: usize = i
        .trim()
        .parse()
        .with_context(|| format!("--shard {s}: I is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard {s}: N is not a number"))?;
    if n == 0 || i >= n {
        bail!("--shard {s}: expected 0 ≤ I < N");
    }
    Ok((i, n))
}

/// Progress on stderr: nothing with `--quiet`; a bar on a terminal; otherwise (a batch log)
/// a plain line at most every 10 s and at the end, with the time left.
struct CliProgress {
    quiet: bool,
    bar: Option<ProgressBar>,
    start: Instant,
    /// When the last plain line was printed, and the tasks computed (not skipped) so far.
    lines: Mutex<(Instant, usize)>,
}

impl CliProgress {
    fn new(total: usize, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} tasks, eta {eta} {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        CliProgress {
            quiet,
            bar,
            start: Instant::now(),
            lines: Mutex::new((Instant::now() - std::time::Duration::from_secs(3600), 0)),
        }
    }
}

/// Seconds left for `remaining` tasks at the pace of the `computed` ones so far (tasks
/// skipped on a resumed run cost nothing and do not count); `None` before the first.
fn remaining_seconds(elapsed: f64, computed: usize, remaining: usize) -> Option<f64> {
    (computed > 0).then(|| elapsed / computed as f64 * remaining as f64)
}

/// A duration for a log line: `42 s`, `17 min`, `3.2 h`.
fn human_duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

/// One progress line of a batch log.
fn progress_line(
    done: usize,
    total: usize,
    elapsed: f64,
    computed: usize,
    resuming: bool,
) -> String {
    let left = match remaining_seconds(elapsed, computed, total.saturating_sub(done)) {
        Some(t) => format!("about {} remaining", human_duration(t)),
        None => "remaining time unknown".into(),
    };
    format!(
        "[wlmap study] {done}/{total} tasks ({:.0}%), {} elapsed, {left}{}",
        100.0 * done as f64 / total.max(1) as f64,
        human_duration(elapsed),
        if resuming { ", resuming" } else { "" }
    )
}

impl Progress for CliProgress {
    fn task_finished(&self, task: &TaskId, done: usize, total: usize, skipped: bool) {
        if self.quiet {
            return;
        }
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(format!("field {} block {}", task.field_id, task.block));
            return;
        }
        let mut lines = self.lines.lock().expect("progress lock");
        if !skipped {
            lines.1 += 1;
        }
        if done == total || lines.0.elapsed().as_secs_f64() >= 10.0 {
            lines.0 = Instant::now();
            let elapsed = self.start.elapsed().as_secs_f64();
            eprintln!("{}", progress_line(done, total, elapsed, lines.1, skipped));
        }
    }
}

pub fn run(a: StudyArgs) -> Result<()> {
    let (config, origin) = load(&a.config, &a.preset)?;
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let study = Study::new(config, &origin)?;
    if a.estimate {
        let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
        let e = wlmap_study::estimate(&study, 5, threads)?;
        println!(
            "estimate for {origin} ({} fields × {} realisations):",
            study.fields.len(),
            study.config.study.realisations
        );
        println!("  simulation: {:.3} ms per realisation", e.simulation * 1e3);
        for (label, t) in &e.per_method {
            println!(
                "  {label:<24} {:>10.3} ms per realisation (reconstruct + detect)",
                t * 1e3
            );
        }
        println!(
            "  total {:.0} CPU s; about {:.0} s ({:.2} h) wall on {} thread(s)",
            e.total_cpu_seconds,
            e.wall_seconds,
            e.wall_seconds / 3600.0,
            e.threads
        );
        return Ok(());
    }
    let out = a
        .out
        .clone()
        .context("--out DIR is required (except with --estimate)")?;
    let total = study.shard_tasks(shard).len();
    let progress = CliProgress::new(total, a.quiet);
    let summary = study.run(
        &out,
        &RunOptions {
            shard,
            threads: a.threads,
        },
        &progress,
    )?;
    if let Some(b) = &progress.bar {
        b.finish();
    }
    eprintln!(
        "{}: {} task(s) computed, {} already done{}; {} tasks in the whole study",
        out.display(),
        summary.computed,
        summary.skipped,
        shard
            .map(|(i, n)| format!(" (shard {i}/{n})"))
            .unwrap_or_default(),
        summary.total_tasks
    );
    Ok(())
}

/// Check that a results directory is complete and combine its tasks into results.json.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Results directories (one, or one per shard) of the same study.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write results.json (default: the first directory).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run_merge(a: MergeArgs) -> Result<()> {
    let dirs: Vec<&std::path::Path> = a.dirs.iter().map(|p| p.as_path()).collect();
    let out = a.out.clone().unwrap_or_else(|| a.dirs[0].clone());
    let m = wlmap_study::merge(&dirs, &out)?;
    eprintln!(
        "merged {} field(s) × {} method(s) into {}",
        m.fields.len(),
        m.manifest.methods.len(),
        out.join("results.json").display()
    );
    Ok(())
}

/// Write tables, figures and report.md from a merged results directory.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Results directory holding results.json.
    dir: PathBuf,
    /// Output directory (default: the results directory).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run_report(a: ReportArgs) -> Result<()> {
    let out = a.out.clone().unwrap_or_else(|| a.dir.clone());
    let results = wlmap_study::read_results(&a.dir)?;
    let written = wlmap_study::write_report(&results, &out)?;
    eprintln!(
        "wrote {} file(s); read {}",
        written.len(),
        out.join("report.md").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remaining_time_follows_the_pace_of_computed_tasks() {
        assert_eq!(remaining_seconds(30.0, 3, 6), Some(60.0));
        assert_eq!(remaining_seconds(5.0, 0, 6), None);
        assert_eq!(remaining_seconds(30.0, 3, 0), Some(0.0));
        let line = progress_line(3, 9, 30.0, 3, false);
        assert_eq!(
            line,
            "[wlmap study] 3/9 tasks (33%), 30 s elapsed, about 60 s remaining"
        );
        assert!(progress_line(5, 9, 1.0, 0, true).ends_with("remaining time unknown, resuming"));
        assert_eq!(human_duration(600.0), "10 min");
        assert_eq!(human_duration(9000.0), "2.5 h");
    }
}
