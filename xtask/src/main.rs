//! `cargo xtask`: the realism runner (render, verify). Only this crate knows the command
//! line and prints.
//!
//! This file is the command line only: the arguments, the thread pool, and the dispatch to
//! the commands in [`cmd`]. The method registry is in [`registry`], the benchmark curves in
//! [`curves`], scene loading in [`scenes`]; each folder's `mod.rs` says what its files may
//! import, and no file imports a file that imports it (directly or not). The `out!` and
//! `out_raw!` macros below are the only items the other files take from here.

/// `println!` that ignores a closed stdout (`| head`) instead of panicking.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

/// `print!` that ignores a closed stdout.
macro_rules! out_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout().lock(), $($t)*);
    }};
}

mod cmd;
mod curves;
mod registry;
mod scenes;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd::{bench, methods, peak_rss, render, stress, verify};

/// The realism runner.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render a scene to a PNG (default: the embedded Cornell box).
    Render(Box<render::RenderArgs>),
    /// Run every method on every scene of the suite and fail on any mismatch.
    Verify(verify::VerifyArgs),
    /// Run time against error for every method's quality knobs (tables and charts).
    Bench(bench::BenchArgs),
    /// The numerical stability suite (scale, translation, degenerate input, ...).
    Stress(stress::StressArgs),
    /// The registered hidden-surface methods, one name per line.
    Methods,
    /// Runs this runner's ARGS as a child and prints its peak memory (for `bench memory`).
    #[command(hide = true)]
    PeakRss(peak_rss::PeakRssArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads
        && let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
    {
        eprintln!("error: cannot start {n} threads: {e}");
        return ExitCode::FAILURE;
    }
    let result = match cli.command {
        Command::Render(a) => render::run(&a),
        Command::Verify(a) => verify::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Stress(a) => stress::run(&a),
        Command::Methods => methods::run(),
        Command::PeakRss(a) => peak_rss::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
