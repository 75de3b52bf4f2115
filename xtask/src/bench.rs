//! `cargo xtask bench`: run time against error for every method with a quality knob, as
//! Markdown and CSV tables and one chart per curve under `target/bench/`; `--criterion` also
//! runs every crate's criterion benches.
//!
//! A curve is registered per method in [`crate::methods::Method::curves`]: it names its knob
//! settings and its reference, and this module times each point (release build, one warm-up,
//! median of repeats) and measures its error against the reference.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use plotters::prelude::*;
use raster_core::{BuildPreset, HiddenSurface, Shot};
use visibility_image::{DepthStorage, RayCast, RayCastBrute, ZBuffer};

use crate::methods::Method;

/// Arguments of `bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Fewer points, smaller images, fewer repeats (a minute or so).
    #[arg(long)]
    quick: bool,
    /// Only the curves of these methods.
    methods: Vec<Method>,
    /// Also run every crate's criterion benches (`cargo bench --workspace --bench '*'`).
    #[arg(long)]
    criterion: bool,
    /// Output folder (default: target/bench).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Settings shared by every curve.
#[derive(Debug, Clone, Copy)]
pub struct Ctx {
    /// Quick mode.
    pub quick: bool,
    /// Timed repeats per point (after one warm-up).
    pub repeats: usize,
}

/// One measured point.
#[derive(Debug, Clone)]
pub struct Point {
    /// The line it belongs to.
    pub variant: String,
    /// The knob setting or input of this point.
    pub setting: String,
    /// Chart x.
    pub x: f64,
    /// Chart y.
    pub y: f64,
    /// Median run time, ms.
    pub time_ms: f64,
    /// Error against the reference.
    pub error: f64,
}

/// A run-time-against-error curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// File-name id.
    pub id: &'static str,
    /// Title.
    pub title: String,
    /// What the error is measured against.
    pub reference: &'static str,
    /// Axis labels.
    pub x_label: &'static str,
    /// Axis labels.
    pub y_label: &'static str,
    /// Log x axis.
    pub x_log: bool,
    /// The points.
    pub points: Vec<Point>,
}

/// Median wall time (ms) of `repeats` runs after one warm-up, and the last result.
pub fn time_median<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut r = f();
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let s = Instant::now();
            r = f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[t.len() / 2], r)
}

/// z-buffer depth storage x far/near ratio: mismatched pixels against f64 ray casting.
pub fn depth_storage_curve(ctx: &Ctx) -> Result<Curve> {
    let size = if ctx.quick { 256 } else { 512 };
    let ratios: &[f64] = if ctx.quick {
        &[10.0, 1e3, 1e5, 1e6]
    } else {
        &[10.0, 1e2, 1e3, 1e4, 1e5, 1e6]
    };
    let mut points = Vec::new();
    for &ratio in ratios {
        let shot = testkit::stress::far_near_ratio(ratio, size, size);
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        for storage in DepthStorage::ALL {
            let z = ZBuffer {
                depth: storage,
                ..ZBuffer::default()
            };
            let (ms, r) = time_median(ctx.repeats, || z.render(&view));
            let err = r.visible.compare(&reference, &view).mismatches as f64;
            points.push(Point {
                variant: storage.name().into(),
                setting: format!("far/near {ratio:.0e}"),
                x: ratio,
                y: err + 1.0,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "zbuffer-depth",
        title: format!("z-buffer depth storage x far/near ratio ({size}x{size}, boxes)"),
        reference: "raycast (f64)",
        x_label: "far/near ratio",
        y_label: "mismatched pixels + 1",
        x_log: true,
        points,
    })
}

fn bench_scenes(quick: bool) -> Result<Vec<(String, Shot)>> {
    let mut v = vec![
        (
            "cornell_box".to_owned(),
            testkit::scenes::cornell_box(256, 256),
        ),
        (
            "spot".to_owned(),
            testkit::scenes::embedded("spot", 256, 256).expect("embedded"),
        ),
    ];
    if let (false, Some(dir)) = (quick, crate::scenes::shared_models()) {
        for n in ["bunny", "dragon"] {
            let mut s = raster_io::load_scene(&dir.join(format!("{n}.toml")))?.shot;
            s.width = 512;
            s.height = 512;
            v.push((n.to_owned(), s));
        }
    }
    Ok(v)
}

/// BVH build presets x scene: build time against traversal time (error: mismatches against
/// the medium preset, always 0).
pub fn bvh_preset_curve(ctx: &Ctx) -> Result<Curve> {
    let mut points = Vec::new();
    for (name, shot) in bench_scenes(ctx.quick)? {
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        for p in BuildPreset::ALL {
            let (build_ms, bvh) = time_median(ctx.repeats.min(3), || view.build_bvh(p));
            let (trace_ms, r) = time_median(ctx.repeats, || RayCast::render_with(&view, &bvh));
            let err = r.visible.compare(&reference, &view).mismatches as f64;
            points.push(Point {
                variant: name.clone(),
                setting: p.name().into(),
                x: build_ms,
                y: trace_ms,
                time_ms: build_ms + trace_ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "bvh-presets",
        title: "BVH build preset: build time against traversal time (raycast)".into(),
        reference: "raycast with the default (fast) preset",
        x_label: "build time (ms)",
        y_label: "traversal time (ms)",
        x_log: true,
        points,
    })
}

/// Brute force against BVH ray casting over scene size (error 0, time only).
pub fn brute_curve(ctx: &Ctx) -> Result<Curve> {
    let size = if ctx.quick { 96 } else { 192 };
    let ns: &[usize] = if ctx.quick {
        &[10, 100, 1000]
    } else {
        &[10, 100, 1000, 4000]
    };
    let mut points = Vec::new();
    for &n in ns {
        let shot = testkit::scenes::random_triangles(3, n, size, size);
        let view = shot.view()?;
        let (bvh_ms, a) = time_median(ctx.repeats, || RayCast.render(&view));
        let (brute_ms, b) = time_median(ctx.repeats.min(3), || RayCastBrute.render(&view));
        let err = a.visible.compare(&b.visible, &view).mismatches as f64;
        for (variant, ms) in [("raycast", bvh_ms), ("raycast-brute", brute_ms)] {
            points.push(Point {
                variant: variant.into(),
                setting: format!("{n} triangles"),
                x: n as f64,
                y: ms,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "raycast-brute",
        title: format!("ray casting: BVH against brute force ({size}x{size}, random triangles)"),
        reference: "each other (must be 0)",
        x_label: "triangles",
        y_label: "time (ms)",
        x_log: true,
        points,
    })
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

/// Draws a curve as a PNG: y on a log axis, one line per variant.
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
                    .draw()
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                for (i, v) in variants.iter().enumerate() {
                    let color = Palette99::pick(i).to_rgba();
                    let mut pts: Vec<(f64, f64)> = curve
                        .points
                        .iter()
                        .filter(|p| &p.variant == v)
                        .map(|p| (pos(p.x), pos(p.y)))
                        .collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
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
    for m in crate::chosen(&a.methods) {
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
