//! Radiosity's curves (`cargo xtask bench radiosity`), on the Cornell box: error against time
//! for each form-factor method and setting, each solver, and mesh size, the error measured
//! against a solution on a much finer mesh (per face: the RMSE of the faces' mean
//! radiosities relative to their mean; the image: the relative RMSE of a 512x512 display
//! away from edges and the light), and hierarchical radiosity's elements, links and time
//! against its epsilon.

use anyhow::Result;
use radiosity::{FormFactors, MeshOptions, Options, Solution, Solver, Stop};
use raster_core::{Buffer, HiddenSurface, Shot};

use crate::curves::vocab::{Ctx, Curve, Point};

struct Reference {
    faces: Vec<(f64, [f64; 3])>,
    image: Buffer<[f32; 3]>,
    mask: Vec<bool>,
    name: String,
}

fn shot() -> Shot {
    testkit::scenes::cornell_box(512, 512)
}

/// Pixels away from face edges (3x3 of one face) and off the light (radiosity below 5).
fn mask(shot: &Shot, image: &Buffer<[f32; 3]>) -> Result<Vec<bool>> {
    let view = shot.view()?;
    let ids = visibility_image::ZBuffer::default().render(&view).visible;
    let ids = ids.ids().as_slice();
    let (w, h) = (shot.width as i64, shot.height as i64);
    Ok((0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let id = ids[i as usize];
            if id == raster_core::BACKGROUND
                || image.as_slice()[i as usize].iter().any(|&c| c > 5.0)
            {
                return false;
            }
            (-1..=1).all(|dy| {
                (-1..=1).all(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    nx >= 0 && ny >= 0 && nx < w && ny < h && ids[(ny * w + nx) as usize] == id
                })
            })
        })
        .collect())
}

fn reference(ctx: &Ctx) -> Result<Reference> {
    let s = shot();
    let max_area = if ctx.quick { 2000.0 } else { 800.0 };
    let o = Options {
        mesh: MeshOptions {
            max_area,
            ..MeshOptions::default()
        },
        form_factors: FormFactors::Hemicube { resolution: 128 },
        stop: Stop {
            tolerance: 1e-6,
            max_iterations: 1000,
        },
        ..Options::default()
    };
    let sol = Solution::solve(&s.scene, &o)?;
    let image = sol.render(&s.camera, s.width, s.height)?;
    Ok(Reference {
        faces: sol.face_means(s.scene.face_count()),
        mask: mask(&s, &image)?,
        image,
        name: format!(
            "hemicube 128, max area {max_area} ({} patches), Gauss-Seidel to 1e-6",
            sol.mesh.patches.len()
        ),
    })
}

/// (per-face relative RMSE, image relative RMSE) of `sol` against `r`.
fn errors(sol: &Solution, r: &Reference) -> Result<(f64, f64)> {
    let s = shot();
    let faces = sol.face_means(s.scene.face_count());
    let (mut se, mut sm, mut n) = (0.0, 0.0, 0.0);
    for (a, b) in faces.iter().zip(&r.faces) {
        if b.0 == 0.0 || b.1.iter().any(|&c| c > 5.0) {
            continue;
        }
        for c in 0..3 {
            se += (a.1[c] - b.1[c]).powi(2);
            sm += b.1[c];
            n += 1.0;
        }
    }
    let face_err = (se / n).sqrt() / (sm / n);
    let img = sol.render(&s.camera, s.width, s.height)?;
    let (mut se, mut sm, mut n) = (0.0, 0.0, 0.0);
    for (i, (a, b)) in img.as_slice().iter().zip(r.image.as_slice()).enumerate() {
        if !r.mask[i] {
            continue;
        }
        for c in 0..3 {
            se += f64::from(a[c] - b[c]).powi(2);
            sm += f64::from(b[c]);
            n += 1.0;
        }
    }
    Ok((face_err, (se / n).sqrt() / (sm / n)))
}

fn point(variant: &str, setting: String, o: &Options, r: &Reference) -> Result<Point> {
    let s = shot();
    let t = std::time::Instant::now();
    let sol = Solution::solve(&s.scene, o)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let (fe, ie) = errors(&sol, r)?;
    Ok(Point {
        variant: variant.into(),
        setting: format!(
            "{setting}: {} patches, face RMSE {:.4}, image RMSE {:.4}",
            sol.mesh.patches.len(),
            fe,
            ie
        ),
        x: ms,
        y: ie.max(1e-6),
        time_ms: ms,
        error: fe,
    })
}

/// Error against time per form-factor method and setting, per solver, and per mesh size.
pub fn radiosity_curve(ctx: &Ctx) -> Result<Curve> {
    let r = reference(ctx)?;
    let mut points = Vec::new();
    let base = |max_area: f64| Options {
        mesh: MeshOptions {
            max_area,
            ..MeshOptions::default()
        },
        ..Options::default()
    };
    let resolutions: &[u32] = if ctx.quick {
        &[16, 64]
    } else {
        &[16, 32, 64, 128]
    };
    for &res in resolutions {
        let o = Options {
            form_factors: FormFactors::Hemicube { resolution: res },
            ..base(4000.0)
        };
        points.push(point(
            "hemicube (max area 4000)",
            format!("resolution {res}"),
            &o,
            &r,
        )?);
    }
    for samples in [1u32, 4] {
        let o = Options {
            form_factors: FormFactors::RayCast { samples },
            ..base(4000.0)
        };
        points.push(point(
            "ray cast (max area 4000)",
            format!("{samples} samples"),
            &o,
            &r,
        )?);
        let o = Options {
            form_factors: FormFactors::Analytic { samples },
            ..base(4000.0)
        };
        points.push(point(
            "analytic, unoccluded (max area 4000)",
            format!("{samples} samples"),
            &o,
            &r,
        )?);
    }
    for solver in [Solver::Jacobi, Solver::GaussSeidel, Solver::Progressive] {
        for it in [1u32, 2, 4, 8, 32] {
            let o = Options {
                solver,
                stop: Stop {
                    tolerance: 0.0,
                    max_iterations: it,
                },
                ..base(4000.0)
            };
            let what = if solver == Solver::Progressive {
                format!("{it} shots per patch")
            } else {
                format!("{it} sweeps")
            };
            points.push(point(
                &format!("solver {} (hemicube 64)", solver.name()),
                what,
                &o,
                &r,
            )?);
        }
    }
    let areas: &[f64] = if ctx.quick {
        &[16000.0, 4000.0]
    } else {
        &[32000.0, 16000.0, 8000.0, 4000.0, 2000.0]
    };
    for &a in areas {
        points.push(point(
            "mesh (hemicube 64)",
            format!("max area {a}"),
            &base(a),
            &r,
        )?);
    }
    Ok(Curve {
        id: "radiosity_cornell".into(),
        title: "Radiosity: the Cornell box, image error against time".into(),
        reference: Box::leak(
            format!(
                "{} (y: relative RMSE of the 512x512 image away from edges and the light; error column: of the faces' means)",
                r.name
            )
            .into_boxed_str(),
        ),
        x_label: "ms",
        y_label: "image relative RMSE",
        x_log: true,
        points,
    })
}

/// Hierarchical radiosity: time against elements, one point per epsilon (root patches of
/// area 8000, elements down to 30), with links and errors in each point's setting.
pub fn hierarchical_curve(ctx: &Ctx) -> Result<Curve> {
    let r = reference(ctx)?;
    let eps: &[f64] = if ctx.quick {
        &[0.02, 0.005]
    } else {
        &[0.05, 0.01, 0.003, 0.001, 0.0005, 0.0003]
    };
    let mut points = Vec::new();
    for &e in eps {
        let o = Options {
            mesh: MeshOptions {
                max_area: 8000.0,
                ..MeshOptions::default()
            },
            hierarchy: Some(radiosity::Hierarchy {
                epsilon: e,
                min_area: 30.0,
                visibility_rays: 4,
            }),
            ..Options::default()
        };
        let s = shot();
        let t = std::time::Instant::now();
        let sol = Solution::solve(&s.scene, &o)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let (fe, ie) = errors(&sol, &r)?;
        let get = |k: &str| sol.report.get(k).unwrap_or(0);
        points.push(Point {
            variant: "hierarchical".into(),
            setting: format!(
                "epsilon {e}: {} elements, {} leaves, {} links, face RMSE {fe:.4}, image RMSE {ie:.4}",
                get("elements"),
                get("patches"),
                get("links")
            ),
            x: get("elements") as f64,
            y: ms,
            time_ms: ms,
            error: fe,
        });
    }
    Ok(Curve {
        id: "radiosity_hierarchical".into(),
        title: "Hierarchical radiosity: time against elements, the Cornell box".into(),
        reference: Box::leak(format!("{} (error column: faces' means)", r.name).into_boxed_str()),
        x_label: "elements",
        y_label: "ms",
        x_log: true,
        points,
    })
}
