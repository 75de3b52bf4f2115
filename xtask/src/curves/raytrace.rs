//! The ray tracer's curves (`cargo xtask bench raytrace`): maximum depth, the weight
//! cut-off and samples per pixel (stratified and adaptive) against an extremely converged
//! render of the mirror-and-glass Cornell box (RMSE of linear RGB against time), and the
//! throughput of rays by kind on the bunny and the dragon beside Embree's primary rays,
//! measured in the same run through ../shared/peers when that folder and its Python
//! environment are present.

use anyhow::Result;
use raster_core::{Buffer, Shot};
use raytrace::{TraceOptions, Tracer};

use crate::curves::vocab::{Ctx, Curve, Point, time_median};

/// Root-mean-square difference of two linear RGB images, over every channel.
fn rmse(a: &Buffer<[f32; 3]>, b: &Buffer<[f32; 3]>) -> f64 {
    let n = a.as_slice().len() * 3;
    let s: f64 = a
        .as_slice()
        .iter()
        .zip(b.as_slice())
        .map(|(p, q)| {
            (0..3)
                .map(|k| (f64::from(p[k]) - f64::from(q[k])).powi(2))
                .sum::<f64>()
        })
        .sum();
    (s / n.max(1) as f64).sqrt()
}

fn scene(ctx: &Ctx) -> Shot {
    let size = if ctx.quick { 64 } else { 128 };
    testkit::scenes::cornell_mirror_glass(size, size)
}

fn run(shot: &Shot, o: TraceOptions, repeats: usize) -> Result<(f64, raytrace::Traced)> {
    let tracer = Tracer::new(&shot.scene, o)?;
    let view = shot.view()?;
    Ok(time_median(repeats, || tracer.render(&view)))
}

/// Maximum depth and the weight cut-off, one sample per pixel, against the same pixels
/// traced to depth 16 with no cut-off.
pub fn depth_weight_curve(ctx: &Ctx) -> Result<Curve> {
    let shot = scene(ctx);
    let converged = TraceOptions {
        max_depth: 16,
        min_weight: 0.0,
        ..TraceOptions::default()
    };
    let (_, reference) = run(&shot, converged, 1)?;
    let mut points = Vec::new();
    for depth in [0u32, 1, 2, 3, 4, 6, 8, 12] {
        let o = TraceOptions {
            max_depth: depth,
            min_weight: 0.0,
            ..TraceOptions::default()
        };
        let (ms, r) = run(&shot, o, ctx.repeats)?;
        let e = rmse(&r.image, &reference.image);
        points.push(Point {
            variant: "max depth (no cut-off)".into(),
            setting: format!("depth {depth}: {} rays", r.counts.rays()),
            x: ms,
            y: e.max(1e-9),
            time_ms: ms,
            error: e,
        });
    }
    for w in [0.3f32, 0.1, 0.03, 0.01, 1e-3, 1e-4] {
        let o = TraceOptions {
            max_depth: 16,
            min_weight: w,
            ..TraceOptions::default()
        };
        let (ms, r) = run(&shot, o, ctx.repeats)?;
        let e = rmse(&r.image, &reference.image);
        points.push(Point {
            variant: "weight cut-off (depth 16)".into(),
            setting: format!(
                "min weight {w}: {} rays, {} cut",
                r.counts.rays(),
                r.counts.cut_by_weight
            ),
            x: ms,
            y: e.max(1e-9),
            time_ms: ms,
            error: e,
        });
    }
    Ok(Curve {
        id: "raytrace_depth_weight".into(),
        title: format!(
            "Ray tracing: depth and weight cut-off, mirror-and-glass Cornell box {}x{}",
            shot.width, shot.height
        ),
        reference: "the same pixel centres traced to depth 16 with no weight cut-off (RMSE of linear RGB)",
        x_label: "ms",
        y_label: "RMSE",
        x_log: true,
        points,
    })
}

/// Samples per pixel, stratified and adaptive, against 256 stratified samples (64 quick).
pub fn samples_curve(ctx: &Ctx) -> Result<Curve> {
    let shot = scene(ctx);
    let top = if ctx.quick { 64 } else { 256 };
    let (_, reference) = run(
        &shot,
        TraceOptions {
            spp: top,
            seed: 0x0ddba11,
            ..TraceOptions::default()
        },
        1,
    )?;
    let mut points = Vec::new();
    let counts: &[u32] = if ctx.quick {
        &[1, 4, 16]
    } else {
        &[1, 4, 9, 16, 36, 64]
    };
    for adaptive in [false, true] {
        for &spp in counts {
            if adaptive && spp < 4 {
                continue;
            }
            let o = TraceOptions {
                spp,
                adaptive,
                ..TraceOptions::default()
            };
            let (ms, r) = run(&shot, o, ctx.repeats.min(3))?;
            let e = rmse(&r.image, &reference.image);
            points.push(Point {
                variant: if adaptive { "adaptive" } else { "stratified" }.into(),
                setting: format!(
                    "{spp} spp: {} primary rays, {} pixels refined",
                    r.counts.primary, r.counts.refined_pixels
                ),
                x: ms,
                y: e.max(1e-9),
                time_ms: ms,
                error: e,
            });
        }
    }
    Ok(Curve {
        id: "raytrace_samples".into(),
        title: format!(
            "Ray tracing: samples per pixel, mirror-and-glass Cornell box {}x{}",
            shot.width, shot.height
        ),
        reference: "256 stratified samples per pixel, another seed (64 with --quick; RMSE of linear RGB)",
        x_label: "ms",
        y_label: "RMSE",
        x_log: true,
        points,
    })
}

/// Embree's primary rays per second on `scene` at `w` x `h` with 2 threads, through
/// ../shared/peers, or None where it cannot run.
pub fn embree_rays_per_s(scene: &std::path::Path, w: u32, h: u32) -> Option<f64> {
    let root = crate::scenes::root();
    let py = root.join(".venv-peers/bin/python");
    let script = root.join("../shared/peers/ref_ids.py");
    if !py.exists() || !script.exists() {
        return None;
    }
    let out = std::process::Command::new(py)
        .arg(script)
        .arg(scene)
        .args([
            "--backend",
            "embree",
            "--width",
            &w.to_string(),
            "--height",
            &h.to_string(),
        ])
        .args(["--time", "5", "--threads", "2", "--json", "/dev/stdout"])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.starts_with('{'))?;
    let key = "\"rays_per_s\": ";
    let at = line.find(key)? + key.len();
    line[at..].split([',', '}']).next()?.trim().parse().ok()
}

/// Rays per second by kind (primary plus shadow, and every ray) at 1920x1080, depth 5,
/// one sample, beside Embree's primary rays in the same run.
pub fn throughput_curve(ctx: &Ctx) -> Result<Curve> {
    let mut points = Vec::new();
    let names: &[&str] = if ctx.quick {
        &["bunny"]
    } else {
        &["bunny", "dragon"]
    };
    let (w, h) = (1920, 1080);
    let mut scenes: Vec<(String, Shot, Option<std::path::PathBuf>)> = Vec::new();
    match crate::scenes::shared_models() {
        Some(dir) => {
            for n in names {
                let p = dir.join(format!("{n}.toml"));
                let s = crate::scenes::load_shot(&p, w, h)?;
                scenes.push(((*n).to_owned(), s, Some(p)));
            }
        }
        None => scenes.push((
            "cornell-mirror-glass".into(),
            testkit::scenes::cornell_mirror_glass(w, h),
            None,
        )),
    }
    for (name, shot, path) in &scenes {
        let tris = shot.scene.triangles().len() as f64;
        let (ms, r) = run(shot, TraceOptions::default(), ctx.repeats.min(5))?;
        let c = r.counts;
        let s = ms / 1e3;
        let ps = (c.primary + c.shadow) as f64 / s / 1e6;
        points.push(Point {
            variant: "raytrace: primary + shadow".into(),
            setting: format!(
                "{name}: {} primary, {} shadow in {ms:.1} ms",
                c.primary, c.shadow
            ),
            x: tris,
            y: ps,
            time_ms: ms,
            error: 0.0,
        });
        points.push(Point {
            variant: "raytrace: every ray".into(),
            setting: format!(
                "{name}: {} rays ({} reflection, {} refraction)",
                c.rays(),
                c.reflection,
                c.refraction
            ),
            x: tris,
            y: c.rays() as f64 / s / 1e6,
            time_ms: ms,
            error: 0.0,
        });
        // Ray casting's primary rays (visibility-image, tile frusta): the visibility part of
        // the same frame.
        let view = shot.view()?;
        let (rc_ms, _) = time_median(ctx.repeats.min(5), || {
            use raster_core::HiddenSurface as _;
            visibility_image::RayCast.render(&view)
        });
        points.push(Point {
            variant: "raycast: primary (visibility only)".into(),
            setting: format!("{name}: {} rays in {rc_ms:.1} ms", w * h),
            x: tris,
            y: f64::from(w * h) / (rc_ms / 1e3) / 1e6,
            time_ms: rc_ms,
            error: 0.0,
        });
        if let Some(e) = path.as_ref().and_then(|p| embree_rays_per_s(p, w, h)) {
            points.push(Point {
                variant: "Embree: primary (2 threads)".into(),
                setting: format!(
                    "{name}: measured in this run; raytrace/Embree {:.2}",
                    ps / (e / 1e6)
                ),
                x: tris,
                y: e / 1e6,
                time_ms: f64::from(w * h) / e * 1e3,
                error: 0.0,
            });
        }
    }
    Ok(Curve {
        id: "raytrace_throughput".into(),
        title: "Ray tracing: rays per second by kind, 1920x1080".into(),
        reference: "Embree 4 (embreex, robust mode) primary rays through ../shared/peers, same run",
        x_label: "triangles",
        y_label: "million rays per second",
        x_log: true,
        points,
    })
}
