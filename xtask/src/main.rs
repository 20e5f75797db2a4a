//! `cargo xtask …`: developer and study tasks (compare, bench). Holds no science: it builds
//! the release binary and runs it, or runs the benchmark harness.

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::bail!("unknown xtask {:?}; available: (none yet)", args);
}
