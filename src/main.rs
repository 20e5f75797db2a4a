//! The `wlmap` command-line tool: a thin shell over [`wlmap_cli`].

fn main() -> std::process::ExitCode {
    wlmap_cli::main()
}
