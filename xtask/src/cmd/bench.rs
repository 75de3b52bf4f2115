//! `cargo xtask bench`: run time against error for every method with a quality knob, as
//! Markdown and CSV tables and one chart per curve under `target/bench/`; `--criterion` also
//! runs every crate's criterion benches.
//!
//! A curve is registered per method in [`Method::curves`] and measured in `crate::curves`
//! (its knob settings, its reference, each point timed in a release build with one warm-up
//! and the median of repeats); this module runs them, draws the charts
//! ([`crate::cmd::chart`]) and writes the tables.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use crate::cmd::chart::chart;
use crate::curves::vocab::{Ctx, Curve};
use crate::registry::method::Method;

/// A group of curves: a method's quality knobs, or the shading curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// A registered hidden-surface method.
    Method(Method),
    /// shading-local: tessellation, highlights, quads, wavelength samples.
    Shading,
    /// The hidden-line methods of visibility-object: time per view with their counters.
    Lines,
    /// radiosity: form factors, solvers, mesh size and the hierarchy on the Cornell box.
    Radiosity,
    /// The z-buffer and ray casting beside llvmpipe and Embree ([`crate::curves::speed`]).
    Speed,
    /// Peak memory of the whole render command, z-buffer against scanline z-buffer
    /// ([`crate::curves::memory`]).
    Memory,
}

/// Every target: the registry's methods, then the shading curves.
static ALL: std::sync::LazyLock<Vec<Target>> = std::sync::LazyLock::new(|| {
    Method::ALL
        .iter()
        .map(|&m| Target::Method(m))
        .chain([
            Target::Lines,
            Target::Radiosity,
            Target::Shading,
            Target::Speed,
            Target::Memory,
        ])
        .collect()
});

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Method(m) => m.name(),
            Target::Shading => "shading",
            Target::Lines => "lines",
            Target::Radiosity => "radiosity",
            Target::Speed => "speed",
            Target::Memory => "memory",
        }
    }
    fn curves(self, ctx: &Ctx) -> Result<Vec<Curve>> {
        match self {
            Target::Method(m) => m.curves(ctx),
            Target::Shading => crate::curves::shading::shading_curves(ctx),
            Target::Lines => Ok(vec![crate::curves::object::line_curve(ctx)?]),
            Target::Radiosity => Ok(vec![
                crate::curves::radiosity::radiosity_curve(ctx)?,
                crate::curves::radiosity::hierarchical_curve(ctx)?,
            ]),
            Target::Speed => Ok(crate::curves::speed::measure(ctx)?.1),
            Target::Memory => Ok(crate::curves::memory::measure(ctx)?.1),
        }
    }
}

impl clap::ValueEnum for Target {
    fn value_variants<'a>() -> &'a [Self] {
        &ALL
    }
    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()))
    }
}

/// Arguments of `bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Fewer points, smaller images, fewer repeats (a minute or so).
    #[arg(long)]
    quick: bool,
    /// Only these curves: method names (their quality knobs), `lines` (the hidden-line
    /// methods), `radiosity`, `shading` (the shading curves of shading-local), `speed`
    /// (the z-buffer and ray casting beside llvmpipe and Embree, same run) or `memory` (the
    /// peak memory of the render command, z-buffer against scanline z-buffer). Default: all.
    targets: Vec<Target>,
    /// Also run every crate's criterion benches (`cargo bench --workspace --bench '*'`).
    #[arg(long)]
    criterion: bool,
    /// Output folder (default: target/bench).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The machine, for every table.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "{cpu}, {cores} cores, {} rayon threads, release build",
        rayon::current_num_threads()
    )
}

/// Runs `bench`.
pub fn run(a: &BenchArgs) -> Result<ExitCode> {
    let ctx = Ctx {
        quick: a.quick,
        repeats: if a.quick { 3 } else { 7 },
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| crate::scenes::root().join("target").join("bench"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let machine = machine();
    out!("machine: {machine}");
    let mut md = format!(
        "# cargo xtask bench{}\n\nMachine: {machine}. Times are medians of {} runs after a warm-up.\n",
        if a.quick { " --quick" } else { "" },
        ctx.repeats
    );
    let mut csv = String::from("curve,variant,setting,time_ms,error,x,y\n");
    let mut written = Vec::new();
    let targets = if a.targets.is_empty() {
        ALL.clone()
    } else {
        a.targets.clone()
    };
    for m in targets {
        let curves = if m == Target::Speed || m == Target::Memory {
            let (table, curves) = if m == Target::Speed {
                crate::curves::speed::measure(&ctx)?
            } else {
                crate::curves::memory::measure(&ctx)?
            };
            md.push_str(&table);
            curves
        } else {
            m.curves(&ctx)?
        };
        for curve in curves {
            write_curve(&mut md, &mut csv, m, &curve);
            let png = out.join(format!("{}.png", curve.id));
            chart(&curve, &png)?;
            written.push(png);
            out!("measured {} ({} points)", curve.title, curve.points.len());
        }
    }
    let mdp = out.join("report.md");
    let csvp = out.join("results.csv");
    raster_io::write_atomic(&mdp, md.as_bytes())?;
    raster_io::write_atomic(&csvp, csv.as_bytes())?;
    out_raw!("{md}");
    out!("wrote {}", mdp.display());
    out!("wrote {}", csvp.display());
    for w in &written {
        out!("wrote {}", w.display());
    }
    if a.criterion {
        return criterion(a.quick);
    }
    Ok(ExitCode::SUCCESS)
}

/// The Markdown table of `curve` (of target `m`) into `md`, its CSV rows into `csv`.
fn write_curve(md: &mut String, csv: &mut String, m: Target, curve: &Curve) {
    let _ = writeln!(
        md,
        "\n## {} ({})\n\nReference: {}. Chart: `{}.png` ({} against {}).\n\n| variant | setting | {} | {} | time ms | error |\n|---|---|---:|---:|---:|---:|",
        curve.title,
        m.name(),
        curve.reference,
        curve.id,
        curve.y_label,
        curve.x_label,
        curve.x_label,
        curve.y_label
    );
    for p in &curve.points {
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.2} | {} |",
            p.variant, p.setting, p.x, p.y, p.time_ms, p.error
        );
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{},{:.6},{:.6}",
            curve.id, p.variant, p.setting, p.time_ms, p.error, p.x, p.y
        );
    }
}

/// `--criterion`: every crate's criterion benches (`cargo bench --workspace --bench '*'`,
/// `-- --quick` with `quick`); failure where they fail.
fn criterion(quick: bool) -> Result<ExitCode> {
    let mut cmd =
        std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(crate::scenes::root())
        .args(["bench", "--workspace", "--bench", "*"]);
    if quick {
        cmd.args(["--", "--quick"]);
    }
    out!("running {cmd:?}");
    let status = cmd.status().context("running cargo bench")?;
    if !status.success() {
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
