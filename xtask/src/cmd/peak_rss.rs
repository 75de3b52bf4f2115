//! `cargo xtask peak-rss -- ARGS` (hidden; `bench memory` runs it): runs this runner (on its
//! own `--threads` count) with ARGS as a child process, its standard output discarded, waits
//! for it, and prints the child's peak resident set size (`getrusage(RUSAGE_CHILDREN)`'s
//! `ru_maxrss`, which covers the one child this process waited for) and its wall time, as
//! `peak_rss_kb N wall_ms T`.
//! Linux only (the unit of `ru_maxrss` is the kilobyte there); elsewhere a clear error.

use std::process::ExitCode;

use anyhow::{Context, Result};

/// Arguments of `peak-rss`.
#[derive(Debug, clap::Args)]
pub struct PeakRssArgs {
    /// The runner's arguments for the child (`render SCENE --method ...`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
    args: Vec<String>,
}

/// Runs `peak-rss`: fails where the child fails (its standard error passes through).
pub fn run(a: &PeakRssArgs) -> Result<ExitCode> {
    let exe = std::env::current_exe().context("finding this runner")?;
    let start = std::time::Instant::now();
    // The child runs on this runner's thread count (`--threads`), as the figures say.
    let status = std::process::Command::new(exe)
        .arg("--threads")
        .arg(rayon::current_num_threads().to_string())
        .args(&a.args)
        .stdout(std::process::Stdio::null())
        .status()
        .context("running the child")?;
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    anyhow::ensure!(status.success(), "the child `{}` failed", a.args.join(" "));
    let kb = children_peak_kb()?;
    out!("peak_rss_kb {kb} wall_ms {wall_ms:.1}");
    Ok(ExitCode::SUCCESS)
}

#[cfg(target_os = "linux")]
fn children_peak_kb() -> Result<u64> {
    use nix::sys::resource::{UsageWho, getrusage};
    let u = getrusage(UsageWho::RUSAGE_CHILDREN).context("getrusage")?;
    u64::try_from(u.max_rss()).context("a negative ru_maxrss")
}

#[cfg(not(target_os = "linux"))]
fn children_peak_kb() -> Result<u64> {
    anyhow::bail!(
        "peak-rss reads the child's peak memory with getrusage as Linux reports it: Linux only"
    )
}
