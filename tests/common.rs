//! Helpers shared by the end-to-end tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `wlmap` binary built for this test run.
pub fn wlmap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wlmap"))
}

/// Runs `wlmap args…` and returns its output.
pub fn run(args: &[&str]) -> Output {
    wlmap().args(args).output().expect("wlmap runs")
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Asserts failure with a one-line `error:` message containing every `needles` entry.
pub fn assert_fails_with(o: &Output, needles: &[&str]) {
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr: {}",
        stderr(o)
    );
    let e = stderr(o);
    let lines: Vec<&str> = e.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(
        lines.len() == 1 || e.starts_with("error:") || e.contains("Usage"),
        "expected a one-line message, got: {e}"
    );
    for n in needles {
        assert!(e.contains(n), "message {e:?} does not mention {n:?}");
    }
    assert_no_repeated_clause(&e);
}

/// Asserts that no clause of a one-line error (the parts between `: `) says the same thing
/// twice, as an error chain does when a message also prints its cause.
pub fn assert_no_repeated_clause(message: &str) {
    let clauses: Vec<&str> = message.trim().split(": ").collect();
    for (i, a) in clauses.iter().enumerate() {
        assert!(
            !clauses[i + 1..].contains(a),
            "the error repeats {a:?}: {message}"
        );
    }
}

/// Files in a directory (names), sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A tiny study: two fields, few realisations, the fast methods; runs in seconds in debug.
pub fn tiny_study_toml(realisations: u64, block: u64) -> String {
    format!(
        r#"
[study]
name = "tiny"
seed = 7
realisations = {realisations}
block = {block}
fields = [53, 88]
mean_map_fields = [53]

[[method]]
label = "KS 3σ"
reconstructor = {{ name = "ks", smoothing_arcmin = 2.0 }}
detector = {{ kind = "snr-clumps", k = 3.0 }}

[[method]]
label = "KS 4σ"
reconstructor = {{ name = "ks", smoothing_arcmin = 2.0 }}
detector = {{ kind = "snr-clumps", k = 4.0 }}
"#
    )
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}
