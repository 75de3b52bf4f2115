//! The shading curves of shading-local (`cargo xtask bench shading`): error against time
//! per shading and tessellation (a tessellated sphere against the exact one), and the seed's
//! known weaknesses, measured (the missed highlight, quad orientation, wavelength samples).

use anyhow::Result;
use glam::{DVec2, DVec3, Vec3};
use raster_core::{Framebuffer, HiddenSurface, Light, Material, Projection, SceneBuilder, Shot};
use shading_local::{Interpolation, ShadeOptions, Shader, Shading};
use visibility_image::ZBuffer;

use crate::curves::vocab::{Ctx, Curve, Point, time_median};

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
