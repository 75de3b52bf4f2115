//! `cargo xtask bench`: run time against error for every method with a quality knob, as
//! Markdown and CSV tables and one chart per curve under `target/bench/`; `--criterion` also
//! runs every crate's criterion benches.
//!
//! A curve is registered per method in [`crate::methods::Method::curves`] and measured in
//! [`crate::curves`] (its knob settings, its reference, each point timed in a release build
//! with one warm-up and the median of repeats); this module runs them, draws the charts and
//! writes the tables.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use plotters::prelude::*;

use crate::curves::{Ctx, Curve};
use crate::methods::Method;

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
}

/// Every target: the registry's methods, then the shading curves.
static ALL: std::sync::LazyLock<Vec<Target>> = std::sync::LazyLock::new(|| {
    Method::ALL
        .iter()
        .map(|&m| Target::Method(m))
        .chain([Target::Lines, Target::Radiosity, Target::Shading])
        .collect()
});

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Method(m) => m.name(),
            Target::Shading => "shading",
            Target::Lines => "lines",
            Target::Radiosity => "radiosity",
        }
    }
    fn curves(self, ctx: &Ctx) -> Result<Vec<Curve>> {
        match self {
            Target::Method(m) => m.curves(ctx),
            Target::Shading => crate::curves::shading_curves(ctx),
            Target::Lines => Ok(vec![crate::curves_object::line_curve(ctx)?]),
            Target::Radiosity => Ok(vec![
                crate::curves_radiosity::radiosity_curve(ctx)?,
                crate::curves_radiosity::hierarchical_curve(ctx)?,
            ]),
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
    /// methods), `radiosity` or `shading` (the shading curves of shading-local). Default:
    /// all.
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

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() -> Result<()> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "cannot register the embedded font");
    Ok(())
}

/// A tick label with three significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        format!("{v:.digits$}")
    }
}

/// Draws a curve as a PNG: y on a log axis, one line per variant, its points joined in the
/// order they were measured.
pub fn chart(curve: &Curve, path: &Path) -> Result<()> {
    register_font()?;
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let pos = |v: f64| v.max(1e-6);
        let xs: Vec<f64> = curve.points.iter().map(|p| pos(p.x)).collect();
        let ys: Vec<f64> = curve.points.iter().map(|p| pos(p.y)).collect();
        let (x0, x1) = xs
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let (y0, y1) = ys
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &y| (a.min(y), b.max(y)));
        let yr = (y0 / 2.0)..(y1 * 2.0);
        let mut variants: Vec<String> = Vec::new();
        for p in &curve.points {
            if !variants.contains(&p.variant) {
                variants.push(p.variant.clone());
            }
        }
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(curve.x_label)
                    .y_desc(curve.y_label)
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .draw()
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                for (i, v) in variants.iter().enumerate() {
                    let color = Palette99::pick(i).to_rgba();
                    let pts: Vec<(f64, f64)> = curve
                        .points
                        .iter()
                        .filter(|p| &p.variant == v)
                        .map(|p| (pos(p.x), pos(p.y)))
                        .collect();
                    // Points are joined in the order of their knob setting, as measured.
                    chart
                        .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                        .map_err(|e| anyhow::anyhow!("{e}"))?
                        .label(v.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            }};
        }
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&curve.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70);
        if curve.x_log {
            draw!(
                builder
                    .build_cartesian_2d((x0 / 1.5..x1 * 1.5).log_scale(), yr.log_scale())
                    .map_err(|e| anyhow::anyhow!("{e}"))?
            );
        } else {
            let pad = ((x1 - x0) * 0.1).max(x1 * 0.05).max(1e-3);
            draw!(
                builder
                    .build_cartesian_2d((x0 - pad).max(0.0)..x1 + pad, yr.log_scale())
                    .map_err(|e| anyhow::anyhow!("{e}"))?
            );
        }
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let img = raster_core::Buffer::from_vec(
        w,
        h,
        buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    )
    .expect("size");
    raster_io::write_png_rgb8(path, &img)?;
    Ok(())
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
        for curve in m.curves(&ctx)? {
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
        let mut cmd =
            std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
        cmd.current_dir(crate::scenes::root())
            .args(["bench", "--workspace", "--bench", "*"]);
        if a.quick {
            cmd.args(["--", "--quick"]);
        }
        out!("running {cmd:?}");
        let status = cmd.status().context("running cargo bench")?;
        if !status.success() {
            return Ok(ExitCode::FAILURE);
        }
    }
    Ok(ExitCode::SUCCESS)
}
