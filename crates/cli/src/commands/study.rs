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

/// Progress on stderr: a bar on a terminal, periodic plain lines otherwise (batch logs).
struct CliProgress {
    bar: Option<ProgressBar>,
    start: Instant,
    last_line: Mutex<Instant>,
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
            bar,
            start: Instant::now(),
            last_line: Mutex::new(Instant::now() - std::time::Duration::from_secs(3600)),
        }
    }
}

impl Progress for CliProgress {
    fn task_finished(&self, task: &TaskId, done: usize, total: usize, skipped: bool) {
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(format!("field {} block {}", task.field_id, task.block));
            return;
        }
        let mut last = self.last_line.lock().expect("progress lock");
        if done == total || last.elapsed().as_secs_f64() >= 10.0 {
            *last = Instant::now();
            let el = self.start.elapsed().as_secs_f64();
            eprintln!(
                "[wlmap study] {done}/{total} tasks ({:.0}%), {el:.0} s elapsed{}",
                100.0 * done as f64 / total.max(1) as f64,
                if skipped { ", resuming" } else { "" }
            );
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
