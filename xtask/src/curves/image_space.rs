//! The curves of the image-space methods of visibility-image (`cargo xtask bench zbuffer
//! raycast ...`): z-buffer depth storage against the far/near ratio, the saved background,
//! BVH build presets, brute-force ray casting, Warnock's sub-pixel coverage and antialiasing,
//! and how a method's time grows with face count and resolution beside the z-buffer's.

use anyhow::Result;
use raster_core::{BuildPreset, HiddenSurface, Shot};
use visibility_image::{DepthStorage, RayCast, RayCastBrute, ZBuffer};

use crate::curves::vocab::{Ctx, Curve, Point, time_median};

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
        id: "zbuffer-depth".into(),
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
            let s = crate::scenes::load_shot(&dir.join(format!("{n}.toml")), 512, 512)?;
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
        id: "bvh-presets".into(),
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
        id: "raycast-brute".into(),
        title: format!("ray casting: BVH against brute force ({size}x{size}, random triangles)"),
        reference: "each other (must be 0)",
        x_label: "triangles",
        y_label: "time (ms)",
        x_log: true,
        points,
    })
}

/// How a method's time grows with face count (the decimated bunnies, the bunny, the dragon
/// at 512x512; Spot and the Cornell box without ../shared/models) and with resolution (Spot,
/// 256x256 to 4096x2160), beside the z-buffer's.
pub fn growth_curves(ctx: &Ctx, m: &dyn HiddenSurface) -> Result<Vec<Curve>> {
    let z = ZBuffer::default();
    let mut scenes: Vec<(String, Shot)> = Vec::new();
    match crate::scenes::shared_models() {
        Some(dir) => {
            let names: &[&str] = if ctx.quick {
                &["bunny_res4", "bunny_res2", "bunny"]
            } else {
                &["bunny_res4", "bunny_res3", "bunny_res2", "bunny", "dragon"]
            };
            for n in names {
                let s = crate::scenes::load_shot(&dir.join(format!("{n}.toml")), 512, 512)?;
                scenes.push(((*n).to_owned(), s));
            }
        }
        None => {
            scenes.push(("cornell_box".into(), testkit::scenes::cornell_box(512, 512)));
            scenes.push((
                "spot".into(),
                testkit::scenes::embedded("spot", 512, 512).expect("embedded"),
            ));
        }
    }
    let mut faces = Vec::new();
    for (name, shot) in &scenes {
        let view = shot.view()?;
        let reference = z.render(&view).visible;
        for (variant, method) in [(m.name(), m), ("zbuffer", &z as &dyn HiddenSurface)] {
            let (ms, r) = time_median(ctx.repeats, || method.render(&view));
            let err = r.visible.compare(&reference, &view).mismatches as f64;
            faces.push(Point {
                variant: variant.into(),
                setting: format!("{name} ({} triangles)", shot.scene.triangles().len()),
                x: shot.scene.triangles().len() as f64,
                y: ms,
                time_ms: ms,
                error: err,
            });
        }
    }
    let sizes: &[(u32, u32)] = if ctx.quick {
        &[(256, 256), (512, 512), (1920, 1080)]
    } else {
        &[
            (256, 256),
            (512, 512),
            (1024, 1024),
            (1920, 1080),
            (4096, 2160),
        ]
    };
    let mut res = Vec::new();
    for &(w, h) in sizes {
        let shot = testkit::scenes::embedded("spot", w, h).expect("embedded");
        let view = shot.view()?;
        let reference = z.render(&view).visible;
        for (variant, method) in [(m.name(), m), ("zbuffer", &z as &dyn HiddenSurface)] {
            let (ms, r) = time_median(ctx.repeats, || method.render(&view));
            let err = r.visible.compare(&reference, &view).mismatches as f64;
            res.push(Point {
                variant: variant.into(),
                setting: format!("spot {w}x{h}"),
                x: f64::from(w) * f64::from(h),
                y: ms,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(vec![
        Curve {
            id: format!("{}-faces", m.name()),
            title: format!(
                "{}: time against face count (512x512), beside the z-buffer",
                m.name()
            ),
            reference: "the z-buffer (error: mismatched pixels against it)",
            x_label: "triangles",
            y_label: "time (ms)",
            x_log: true,
            points: faces,
        },
        Curve {
            id: format!("{}-resolution", m.name()),
            title: format!(
                "{}: time against resolution (Spot), beside the z-buffer",
                m.name()
            ),
            reference: "the z-buffer (error: mismatched pixels against it)",
            x_label: "pixels",
            y_label: "time (ms)",
            x_log: true,
            points: res,
        },
    ])
}

/// Warnock's sub-pixel levels against coverage error: per pixel, the fraction of the pixel's
/// area covered by its own face, estimated by Warnock at `2^level` x `2^level` sub-pixel
/// centres, against the exact area of the Weiler–Atherton fragments of that face inside the
/// pixel (Cornell box and the Platonic solids).
pub fn warnock_coverage_curve(ctx: &Ctx) -> Result<Curve> {
    use raster_core::Framebuffer;
    use visibility_image::Warnock;
    let size = if ctx.quick { 48 } else { 96 };
    let mut points = Vec::new();
    for (name, shot) in antialias_shots(size) {
        let view = shot.view()?;
        let vis = Warnock::default().render(&view).visible;
        let areas = exact_face_areas(&view);
        let exact = raster_core::Buffer::par_from_fn(size, size, |x, y| {
            let own = vis.ids().get(x, y);
            areas[(y * size + x) as usize]
                .iter()
                .filter(|&&(f, _)| f == own)
                .map(|&(_, a)| a)
                .sum::<f64>()
        });
        for level in 0..=if ctx.quick { 2 } else { 3 } {
            let w = Warnock { subpixel: level };
            let (ms, cov) = time_median(ctx.repeats.min(3), || w.coverage(&view, &vis));
            let cov = anyhow::Context::context(cov, "coverage within the size caps")?;
            let (mut sum, mut n) = (0.0, 0u64);
            for y in 0..size {
                for x in 0..size {
                    if vis.ids().get(x, y) != raster_core::BACKGROUND {
                        sum += (f64::from(cov.get(x, y)) - exact.get(x, y)).abs();
                        n += 1;
                    }
                }
            }
            let err = sum / n.max(1) as f64;
            points.push(Point {
                variant: name.into(),
                setting: format!("{0}x{0} samples per pixel", 1 << level),
                x: ms,
                y: err + 1e-9,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "warnock-coverage".into(),
        title: format!("Warnock: sub-pixel level against coverage error ({size}x{size})"),
        reference: "the exact area of the Weiler-Atherton fragments inside each pixel",
        x_label: "time (ms)",
        y_label: "mean coverage error per pixel",
        x_log: true,
        points,
    })
}

/// The two scenes of Warnock's sub-pixel curves, at `size` x `size`.
fn antialias_shots(size: u32) -> [(&'static str, Shot); 2] {
    [
        ("cornell_box", testkit::scenes::cornell_box(size, size)),
        (
            "platonic_solids",
            testkit::scenes::embedded("platonic_solids", size, size).expect("embedded"),
        ),
    ]
}

/// Per pixel (row-major), the exact area (in pixels) of each face visible in it: the
/// Weiler-Atherton fragments (object precision) intersected with each pixel square their box
/// reaches.
fn exact_face_areas(view: &raster_core::View<'_>) -> Vec<Vec<(u32, f64)>> {
    use raster_core::Region;
    let (w, h) = (view.width(), view.height());
    let one = 1i64 << raster_core::SUBPIXEL_BITS;
    let (frags, _) = visibility_image::WeilerAtherton::fragments(view);
    let mut areas = vec![Vec::new(); w as usize * h as usize];
    for f in &frags {
        let Some((lo, hi)) = f.region.bounds() else {
            continue;
        };
        let px = |v: i64, n: u32| v.div_euclid(one).clamp(0, i64::from(n) - 1) as u32;
        for y in px(lo.y, h)..=px(hi.y, h) {
            for x in px(lo.x, w)..=px(hi.x, w) {
                let (x0, y0) = (i64::from(x) * one, i64::from(y) * one);
                let square = Region::from_contour(vec![
                    glam::I64Vec2::new(x0, y0),
                    glam::I64Vec2::new(x0 + one, y0),
                    glam::I64Vec2::new(x0 + one, y0 + one),
                    glam::I64Vec2::new(x0, y0 + one),
                ]);
                if let Ok(r) = f.region.intersection(&square) {
                    let a = r.area_px();
                    if a > 0.0 {
                        areas[(y * w + x) as usize].push((f.face, a));
                    }
                }
            }
        }
    }
    areas
}

/// A flat colour per face, distinct for neighbouring ids (the background black), so that an
/// antialiased pixel's colour is its faces' areas weighting their colours.
fn face_colour(face: u32) -> [f32; 3] {
    if face == raster_core::BACKGROUND {
        return [0.0; 3];
    }
    let h = face.wrapping_mul(0x9E37_79B9);
    [h >> 24, (h >> 16) & 0xff, (h >> 8) & 0xff].map(|c| 0.2 + 0.8 * c as f32 / 255.0)
}

/// Warnock's antialiasing level against its image error and its cost: the image of
/// [`visibility_image::Warnock::antialias`] at levels 1 to 4 (3 quick), faces in flat
/// colours, against the exact area-weighted image (each face's colour weighted by the exact
/// area of its Weiler-Atherton fragments in the pixel); the error is the mean absolute
/// difference per pixel and channel, over the whole image.
pub fn warnock_antialias_curve(ctx: &Ctx) -> Result<Curve> {
    use raster_core::Framebuffer;
    use visibility_image::Warnock;
    let size = if ctx.quick { 48 } else { 96 };
    let mut points = Vec::new();
    for (name, shot) in antialias_shots(size) {
        let view = shot.view()?;
        let areas = exact_face_areas(&view);
        let exact = raster_core::Buffer::par_from_fn(size, size, |x, y| {
            let mut c = [0.0f64; 3];
            for &(f, a) in &areas[(y * size + x) as usize] {
                for (k, v) in face_colour(f).into_iter().enumerate() {
                    c[k] += a * f64::from(v);
                }
            }
            c
        });
        let flat =
            |_: &raster_core::View<'_>, vis: &raster_core::VisibleSet| vis.ids().map(face_colour);
        for level in 1..=if ctx.quick { 3 } else { 4 } {
            let (ms, r) = time_median(ctx.repeats.min(3), || {
                Warnock::antialias(&view, level, flat)
            });
            let (img, _) =
                r.ok_or_else(|| anyhow::anyhow!("antialias level {level} within the size caps"))?;
            let mut sum = 0.0;
            for y in 0..size {
                for x in 0..size {
                    let (a, b) = (img.get(x, y), exact.get(x, y));
                    sum += (0..3).map(|k| (f64::from(a[k]) - b[k]).abs()).sum::<f64>();
                }
            }
            let err = sum / (3 * size * size) as f64;
            points.push(Point {
                variant: name.into(),
                setting: format!("level {level} ({0}x{0})", 1 << level),
                x: ms,
                y: err + 1e-9,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "warnock-antialias".into(),
        title: format!("Warnock --antialias: level against image error ({size}x{size})"),
        reference: "each face's colour weighted by the exact area of its Weiler-Atherton fragments in the pixel",
        x_label: "time (ms)",
        y_label: "mean absolute error per pixel and channel",
        x_log: true,
        points,
    })
}

/// The saved background z-buffer: 100 frames of Spot flying round the Cornell box, rendered
/// in full and over the saved static part (the time per frame of each).
pub fn saved_background_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_image::SavedBackground;
    let size = if ctx.quick { 256 } else { 512 };
    let frames = if ctx.quick { 20 } else { 100 };
    let z = ZBuffer {
        cull_backfaces: false,
        ..ZBuffer::default()
    };
    let shots: Vec<Shot> = (0..frames)
        .map(|k| testkit::scenes::spot_in_cornell_box(f64::from(k) / f64::from(frames), size, size))
        .collect();
    let statics = testkit::scenes::cornell_box_objects();
    let first = shots[0].view()?;
    let (save_ms, saved) = time_median(ctx.repeats.min(3), || {
        SavedBackground::new(&first, &statics)
    });
    let views: Vec<raster_core::View<'_>> =
        shots.iter().map(Shot::view).collect::<Result<_, _>>()?;
    let (full_ms, _) = time_median(ctx.repeats.min(3), || {
        views
            .iter()
            .map(|v| z.render(v).visible.covered())
            .sum::<u64>()
    });
    let mut errors = 0u64;
    let (saved_ms, _) = time_median(ctx.repeats.min(3), || {
        views
            .iter()
            .map(|v| saved.frame(v).map(|f| f.0.covered()).unwrap_or(0))
            .sum::<u64>()
    });
    for v in &views {
        let (a, _) = saved.frame(v)?;
        errors += a.compare(&z.render(v).visible, v).mismatches;
    }
    let per = |ms: f64| ms / f64::from(frames);
    Ok(Curve {
        id: "saved-background".into(),
        title: format!(
            "saved background z-buffer: {frames} frames of Spot round the Cornell box ({size}x{size})"
        ),
        reference: "the full z-buffer render of each frame (error: mismatched pixels, summed)",
        x_label: "frame",
        y_label: "time per frame (ms)",
        x_log: false,
        points: vec![
            Point {
                variant: "full z-buffer".into(),
                setting: "every frame from scratch".into(),
                x: 1.0,
                y: per(full_ms),
                time_ms: per(full_ms),
                error: 0.0,
            },
            Point {
                variant: "saved background".into(),
                setting: format!("static part saved once ({save_ms:.2} ms)"),
                x: 1.0,
                y: per(saved_ms),
                time_ms: per(saved_ms),
                error: errors as f64,
            },
        ],
    })
}
