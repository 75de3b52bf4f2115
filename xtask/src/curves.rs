//! The run-time-against-error curves of `cargo xtask bench`: the types (`Ctx`, `Curve`,
//! `Point`), the timing helper, and the curve of each method's quality knob, registered in
//! [`crate::methods::Method::curves`].

use std::time::Instant;

use anyhow::Result;
use raster_core::{BuildPreset, HiddenSurface, Shot};
use visibility_image::{DepthStorage, RayCast, RayCastBrute, ZBuffer};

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
/// ray casting with the default preset, always 0).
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
