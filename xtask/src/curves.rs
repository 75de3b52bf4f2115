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
    pub id: String,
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
pub fn growth_curves(ctx: &Ctx, method: crate::methods::Method) -> Result<Vec<Curve>> {
    use crate::methods::Method;
    let m = method.instance();
    let z = Method::ZBuffer.instance();
    let mut scenes: Vec<(String, Shot)> = Vec::new();
    match crate::scenes::shared_models() {
        Some(dir) => {
            let names: &[&str] = if ctx.quick {
                &["bunny_res4", "bunny_res2", "bunny"]
            } else {
                &["bunny_res4", "bunny_res3", "bunny_res2", "bunny", "dragon"]
            };
            for n in names {
                let mut s = raster_io::load_scene(&dir.join(format!("{n}.toml")))?.shot;
                s.width = 512;
                s.height = 512;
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
        for (variant, method) in [(m.name(), &m), ("zbuffer", &z)] {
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
        for (variant, method) in [(m.name(), &m), ("zbuffer", &z)] {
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
    use raster_core::{Framebuffer, Region};
    use visibility_image::{Warnock, WeilerAtherton};
    let size = if ctx.quick { 48 } else { 96 };
    let one = 1i64 << raster_core::SUBPIXEL_BITS;
    let mut points = Vec::new();
    for (name, shot) in [
        ("cornell_box", testkit::scenes::cornell_box(size, size)),
        (
            "platonic_solids",
            testkit::scenes::embedded("platonic_solids", size, size).expect("embedded"),
        ),
    ] {
        let view = shot.view()?;
        let vis = Warnock::default().render(&view).visible;
        // Exact coverage: each fragment against each pixel square its box reaches.
        let (frags, _) = WeilerAtherton::fragments(&view);
        let mut exact = raster_core::Buffer::new(size, size, 0.0f64);
        for f in &frags {
            let Some((lo, hi)) = f.region.bounds() else {
                continue;
            };
            let px = |v: i64, n: u32| v.div_euclid(one).clamp(0, i64::from(n) - 1) as u32;
            for y in px(lo.y, size)..=px(hi.y, size) {
                for x in px(lo.x, size)..=px(hi.x, size) {
                    if vis.ids().get(x, y) != f.face {
                        continue;
                    }
                    let (x0, y0) = (i64::from(x) * one, i64::from(y) * one);
                    let square = Region::from_contour(vec![
                        glam::I64Vec2::new(x0, y0),
                        glam::I64Vec2::new(x0 + one, y0),
                        glam::I64Vec2::new(x0 + one, y0 + one),
                        glam::I64Vec2::new(x0, y0 + one),
                    ]);
                    if let Ok(r) = f.region.intersection(&square) {
                        let a = exact.get(x, y) + r.area_px();
                        exact.set(x, y, a);
                    }
                }
            }
        }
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

// The shading curves (shading-local): error against time per shading and tessellation, and
// the seed's known weaknesses, measured.

use glam::{DVec2, DVec3, Vec3};
use raster_core::{Framebuffer, Light, Material, Projection, SceneBuilder};
use shading_local::{Interpolation, ShadeOptions, Shader, Shading};

const SHADINGS: [(Shading, &str); 3] = [
    (Shading::Flat, "flat"),
    (Shading::Gouraud, "gouraud"),
    (Shading::Phong, "phong"),
];

fn shiny() -> Material {
    Material {
        name: "shiny".into(),
        ka: Vec3::new(0.7, 0.5, 0.3),
        kd: Vec3::new(0.7, 0.5, 0.3),
        ks: Vec3::splat(0.5),
        ns: 40.0,
        illum: 2,
        ..Material::default()
    }
}

fn lights(b: &mut SceneBuilder) {
    b.ambient(Vec3::splat(0.05));
    b.light(Light::Point {
        position: Vec3::new(-2.0, 3.0, 4.0),
        intensity: Vec3::splat(0.9),
        attenuation: Vec3::new(1.0, 0.0, 0.0),
    });
    b.light(Light::Directional {
        direction: Vec3::new(1.0, -0.5, -1.0),
        intensity: Vec3::splat(0.3),
    });
}

/// A unit icosphere subdivided `level` times, seen from z = 3.2.
fn sphere_shot(level: u32, size: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let m = b.material(shiny());
    testkit::meshes::add_icosphere(&mut b, level, m, |p| p);
    lights(&mut b);
    Shot {
        scene: b.build().expect("valid"),
        camera: raster_core::Camera::new(
            DVec3::new(0.0, 0.0, 3.2),
            DVec3::ZERO,
            DVec3::Y,
            Projection::Perspective { fovy_deg: 45.0 },
            0.5,
            10.0,
        )
        .expect("valid"),
        width: size,
        height: size,
    }
}

/// The exact sphere: per pixel, the analytic hit of the centre ray on the unit sphere, shaded
/// with the analytic normal by the same model. None where the ray misses.
fn exact_sphere(shot: &Shot, shader: &Shader) -> raster_core::Buffer<Option<[f32; 3]>> {
    let view = shot.view().expect("valid");
    let cam = view.camera();
    raster_core::Buffer::par_from_fn(shot.width, shot.height, |x, y| {
        let (o, d) = view.pixel_ray(x, y);
        let (o, d) = (cam.eye() + cam.dir_to_world(o), cam.dir_to_world(d));
        // |o + t d|^2 = 1.
        let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / (2.0 * a);
        let p = o + d * t;
        Some(
            shader
                .model()
                .evaluate_rgb(
                    0,
                    p,
                    p.normalize(),
                    (cam.eye() - p).normalize(),
                    &mut Default::default(),
                )
                .to_array(),
        )
    })
}

/// Sphere tessellation x shading: RMSE and largest error against the exact sphere over the
/// pixels both cover, against time; and the silhouette pixels where coverage differs.
pub fn sphere_curves(ctx: &Ctx) -> Result<Vec<Curve>> {
    let size = if ctx.quick { 160 } else { 384 };
    let levels: Vec<u32> = if ctx.quick {
        vec![0, 1, 2, 3]
    } else {
        (0..=5).collect()
    };
    let (mut rmse, mut max, mut silhouette) = (Vec::new(), Vec::new(), Vec::new());
    for &level in &levels {
        let shot = sphere_shot(level, size);
        let view = shot.view()?;
        let vis = ZBuffer::default().render(&view).visible;
        let faces = shot.scene.face_count();
        let mut exact_done = false;
        for (shading, name) in SHADINGS {
            let shader = Shader::new(
                &shot.scene,
                ShadeOptions {
                    shading,
                    ..ShadeOptions::default()
                },
            )?;
            let exact = exact_sphere(&shot, &shader);
            let (ms, out) = time_median(ctx.repeats, || shader.shade(&view, &vis));
            let (mut sum, mut n, mut worst, mut sil) = (0.0f64, 0u64, 0.0f64, 0u64);
            for y in 0..shot.height {
                for x in 0..shot.width {
                    let covered = vis.ids().get(x, y) != raster_core::BACKGROUND;
                    match (exact.get(x, y), covered) {
                        (Some(e), true) => {
                            let g = out.image.get(x, y);
                            for k in 0..3 {
                                let d = f64::from(g[k] - e[k]);
                                sum += d * d;
                                worst = worst.max(d.abs());
                            }
                            n += 3;
                        }
                        (None, false) => {}
                        _ => sil += 1,
                    }
                }
            }
            let setting = format!("level {level} ({faces} faces)");
            let e = (sum / n.max(1) as f64).sqrt();
            rmse.push(Point {
                variant: name.into(),
                setting: setting.clone(),
                x: ms,
                y: e,
                time_ms: ms,
                error: e,
            });
            max.push(Point {
                variant: name.into(),
                setting: setting.clone(),
                x: ms,
                y: worst,
                time_ms: ms,
                error: worst,
            });
            if !exact_done {
                silhouette.push(Point {
                    variant: "coverage".into(),
                    setting,
                    x: faces as f64,
                    y: sil as f64 + 1.0,
                    time_ms: 0.0,
                    error: sil as f64,
                });
                exact_done = true;
            }
        }
    }
    Ok(vec![
        Curve {
            id: "shading-sphere-rmse".into(),
            title: format!(
                "shading a tessellated sphere: RMSE against the exact sphere ({size}x{size})"
            ),
            reference: "the exact sphere, shaded per pixel from its analytic normal",
            x_label: "shading time (ms)",
            y_label: "RMSE (linear RGB)",
            x_log: true,
            points: rmse,
        },
        Curve {
            id: "shading-sphere-max".into(),
            title: format!("shading a tessellated sphere: largest error ({size}x{size})"),
            reference: "the exact sphere, shaded per pixel from its analytic normal",
            x_label: "shading time (ms)",
            y_label: "largest error (linear RGB)",
            x_log: true,
            points: max,
        },
        Curve {
            id: "shading-silhouette".into(),
            title: format!(
                "the polygonal silhouette: pixels covered by only one of the tessellated and the exact sphere ({size}x{size})"
            ),
            reference: "the exact sphere's coverage",
            x_label: "faces",
            y_label: "silhouette pixels + 1",
            x_log: true,
            points: silhouette,
        },
    ])
}

/// A large square face under a point light close above its middle, with a tight highlight:
/// Gouraud shading, which evaluates only at the corners, misses the highlight inside; Phong
/// finds it. Error: the largest difference from the model evaluated exactly per pixel.
pub fn highlight_curve(ctx: &Ctx) -> Result<Curve> {
    let size = if ctx.quick { 128 } else { 256 };
    let mut points = Vec::new();
    for h in [0.25f32, 0.5, 1.0, 2.0] {
        let mut b = SceneBuilder::new();
        let m = b.material(Material {
            ns: 80.0,
            ..shiny()
        });
        let q = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
            .map(|p| b.position(Vec3::new(p[0], 0.0, p[1])));
        b.face(&[q[0], q[3], q[2], q[1]], m);
        b.ambient(Vec3::splat(0.05));
        b.light(Light::Point {
            position: Vec3::new(0.0, h, 0.0),
            intensity: Vec3::ONE,
            attenuation: Vec3::new(1.0, 0.0, 0.0),
        });
        let shot = Shot {
            scene: b.build()?,
            camera: raster_core::Camera::new(
                DVec3::new(0.0, 4.0, 0.01),
                DVec3::ZERO,
                DVec3::Y,
                Projection::Perspective { fovy_deg: 60.0 },
                0.5,
                20.0,
            )?,
            width: size,
            height: size,
        };
        let view = shot.view()?;
        let vis = ZBuffer::default().render(&view).visible;
        let exact = Shader::new(
            &shot.scene,
            ShadeOptions {
                shading: Shading::Phong,
                normals: raster_core::NormalSource::Face,
                ..ShadeOptions::default()
            },
        )?
        .shade(&view, &vis)
        .image;
        for (shading, name) in [(Shading::Gouraud, "gouraud"), (Shading::Phong, "phong")] {
            let shader = Shader::new(
                &shot.scene,
                ShadeOptions {
                    shading,
                    ..ShadeOptions::default()
                },
            )?;
            let (ms, out) = time_median(ctx.repeats, || shader.shade(&view, &vis));
            let worst = exact
                .as_slice()
                .iter()
                .zip(out.image.as_slice())
                .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
                .fold(0.0f32, f32::max);
            points.push(Point {
                variant: name.into(),
                setting: format!("light {h} above the middle"),
                x: f64::from(h),
                y: f64::from(worst) + 1e-6,
                time_ms: ms,
                error: f64::from(worst),
            });
        }
    }
    Ok(Curve {
        id: "shading-highlight".into(),
        title: format!("a highlight inside a large face: largest error ({size}x{size})"),
        reference: "the model evaluated exactly at every pixel (Phong with the face normal)",
        x_label: "light height above the face",
        y_label: "largest error (linear RGB)",
        x_log: true,
        points,
    })
}

/// The orientation dependence of interpolating over a quad in screen space (the seed's
/// scanline interpolation): the corner values of a quad interpolated at fixed points of the
/// quad, with the quad turned in the image; the change from the unturned quad's values.
/// Interpolation over the quad's triangles (linear in the image per triangle) does not
/// depend on the turn.
pub fn quad_orientation_curve(_ctx: &Ctx) -> Result<Curve> {
    // A trapezoid with different intensities at its corners, in pixels.
    let quad = [
        DVec2::new(0.0, 0.0),
        DVec2::new(120.0, 10.0),
        DVec2::new(100.0, 90.0),
        DVec2::new(15.0, 70.0),
    ];
    let vals = [
        [1.0f32, 0.0, 0.0],
        [0.2, 0.0, 0.0],
        [0.9, 0.0, 0.0],
        [0.0, 0.0, 0.0],
    ];
    // Sample points by bilinear coordinates, mapped into the quad.
    let samples: Vec<DVec2> = (1..8)
        .flat_map(|i| (1..8).map(move |j| (f64::from(i) / 8.0, f64::from(j) / 8.0)))
        .map(|(u, v)| {
            let a = quad[0].lerp(quad[1], u);
            let b = quad[3].lerp(quad[2], u);
            a.lerp(b, v)
        })
        .collect();
    let turn = |p: DVec2, a: f64| {
        let c = DVec2::new(60.0, 45.0);
        let q = p - c;
        c + DVec2::new(q.x * a.cos() - q.y * a.sin(), q.x * a.sin() + q.y * a.cos())
    };
    // The triangle interpolation (fan from vertex 0), which turns with the quad.
    let tri_interp = |q: &[DVec2; 4], p: DVec2| -> f32 {
        for (i, j) in [(1, 2), (2, 3)] {
            let (e1, e2) = (q[i] - q[0], q[j] - q[0]);
            let d = e1.perp_dot(e2);
            let b1 = (p - q[0]).perp_dot(e2) / d;
            let b2 = e1.perp_dot(p - q[0]) / d;
            if b1 >= -1e-9 && b2 >= -1e-9 && b1 + b2 <= 1.0 + 1e-9 {
                return (f64::from(vals[0][0]) * (1.0 - b1 - b2)
                    + f64::from(vals[i][0]) * b1
                    + f64::from(vals[j][0]) * b2) as f32;
            }
        }
        0.0
    };
    let base_scan: Vec<f32> = samples
        .iter()
        .map(|&p| shading_local::scanline_interpolate(&quad, &vals, p)[0])
        .collect();
    let base_tri: Vec<f32> = samples.iter().map(|&p| tri_interp(&quad, p)).collect();
    let mut points = Vec::new();
    for deg in [0.0f64, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0] {
        let a = deg.to_radians();
        let q = quad.map(|p| turn(p, a));
        let scan = samples
            .iter()
            .zip(&base_scan)
            .map(|(&p, &b)| {
                (shading_local::scanline_interpolate(&q, &vals, turn(p, a))[0] - b).abs()
            })
            .fold(0.0f32, f32::max);
        let tri = samples
            .iter()
            .zip(&base_tri)
            .map(|(&p, &b)| (tri_interp(&q, turn(p, a)) - b).abs())
            .fold(0.0f32, f32::max);
        for (variant, change) in [("screen (scanline)", scan), ("triangles", tri)] {
            points.push(Point {
                variant: variant.into(),
                setting: format!("turned {deg} degrees"),
                x: deg.max(1.0),
                y: f64::from(change) + 1e-6,
                time_ms: 0.0,
                error: f64::from(change),
            });
        }
    }
    Ok(Curve {
        id: "shading-quad-orientation".into(),
        title: "interpolating over a quad: change of the value at fixed points of the quad when it turns in the image".into(),
        reference: "the same quad unturned",
        x_label: "turn (degrees; 0 drawn at 1)",
        y_label: "largest change + 1e-6",
        x_log: false,
        points,
    })
}

/// 3 wavelength samples (RGB) against 4 to 9: shading time and the largest difference from
/// the 9-sample image, Phong on the Cornell box and Spot.
pub fn spectral_curve(ctx: &Ctx) -> Result<Curve> {
    let size = if ctx.quick { 128 } else { 256 };
    let mut points = Vec::new();
    for (name, shot) in [
        ("cornell_box", testkit::scenes::cornell_box(size, size)),
        (
            "spot",
            testkit::scenes::embedded("spot", size, size).expect("embedded"),
        ),
    ] {
        let view = shot.view()?;
        let vis = ZBuffer::default().render(&view).visible;
        let run = |n: usize| -> Result<(f64, raster_core::Buffer<[f32; 3]>)> {
            let shader = Shader::new(
                &shot.scene,
                ShadeOptions {
                    shading: Shading::Phong,
                    interpolation: Interpolation::Screen,
                    samples: n,
                    ..ShadeOptions::default()
                },
            )?;
            let (ms, out) = time_median(ctx.repeats, || shader.shade(&view, &vis));
            Ok((ms, out.image))
        };
        let (_, nine) = run(9)?;
        for n in 3..=9 {
            let (ms, img) = run(n)?;
            let d = img
                .as_slice()
                .iter()
                .zip(nine.as_slice())
                .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
                .fold(0.0f32, f32::max);
            points.push(Point {
                variant: name.into(),
                setting: format!("{n} samples"),
                x: ms,
                y: f64::from(d) + 1e-6,
                time_ms: ms,
                error: f64::from(d),
            });
        }
    }
    Ok(Curve {
        id: "shading-spectral".into(),
        title: format!(
            "wavelength samples: time against the difference from 9 samples (Phong, {size}x{size})"
        ),
        reference: "the same scene with 9 samples",
        x_label: "shading time (ms)",
        y_label: "largest difference + 1e-6",
        x_log: false,
        points,
    })
}

/// Every shading curve.
pub fn shading_curves(ctx: &Ctx) -> Result<Vec<Curve>> {
    let mut v = sphere_curves(ctx)?;
    v.push(highlight_curve(ctx)?);
    v.push(quad_orientation_curve(ctx)?);
    v.push(spectral_curve(ctx)?);
    Ok(v)
}
