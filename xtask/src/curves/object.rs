//! The curves of visibility-object (`cargo xtask bench lines convex-backface`): the time per
//! view of Roberts and Appel on the models, one thread, with their counters, beside
//! the OpenCASCADE polygonal hidden-line times divided by 20 (the target); back-face removal
//! against the z-buffer on one convex object.

use anyhow::Result;
use raster_core::{EdgeSelection, HiddenLine, HiddenSurface, Shot, check_lines};
use visibility_image::{RayCast, ZBuffer};

use crate::curves::vocab::{Ctx, Curve, Point, timed};

/// OpenCASCADE's polygonal hidden-line algorithm (HLRBRep_PolyAlgo) on this machine kind,
/// 512 x 512 views, ms (issue 10): the scene, its edges and the time.
pub const OCC_MS: [(&str, bool, f64); 3] = [
    ("platonic_solids", false, 2.2),
    ("bunny_res3", false, 360.0),
    ("fandisk", true, 1300.0),
];

/// The counters a line drawing's setting shows.
const COUNTERS: [&str; 8] = [
    "line_contour_pairs",
    "edge_volume_pairs",
    "rejected_by_depth_interval",
    "rejected_by_rectangle",
    "rejected_by_dop8",
    "rejected_by_sphere",
    "crossings",
    "piercings",
];

fn scene(name: &str, size: u32) -> Result<Option<Shot>> {
    if let Some(s) = testkit::scenes::embedded(name, size, size) {
        return Ok(Some(s));
    }
    let Some(dir) = crate::scenes::shared_models() else {
        return Ok(None);
    };
    let s = crate::scenes::load_shot(&dir.join(format!("{name}.toml")), size, size)?;
    Ok(Some(s))
}

/// A hidden-line method of visibility-object, drawing the given edges.
type LineConstructor = fn(EdgeSelection) -> Box<dyn HiddenLine>;

/// Roberts' edge-volume tests, drawing `edges`.
fn roberts(edges: EdgeSelection) -> Box<dyn HiddenLine> {
    Box::new(visibility_object::Roberts { edges })
}

/// Appel's quantitative invisibility, drawing `edges`.
fn appel(edges: EdgeSelection) -> Box<dyn HiddenLine> {
    Box::new(visibility_object::Appel { edges })
}

/// Time per view of Roberts and Appel (every edge; fandisk also its feature edges) at
/// 512 x 512 on one thread, against face count, with the OpenCASCADE times / 20.
pub fn line_curve(ctx: &Ctx) -> Result<Curve> {
    let names: &[&str] = if ctx.quick {
        &["platonic_solids", "chamfer_cube", "bunny_res3"]
    } else {
        &[
            "platonic_solids",
            "chamfer_cube",
            "fandisk",
            "rocker_arm",
            "bunny_res3",
            "beetle",
        ]
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut points = Vec::new();
    for &name in names {
        let Some(shot) = scene(name, 512)? else {
            continue;
        };
        let view = shot.view()?;
        let faces = shot.scene.face_count() as f64;
        let z = ZBuffer::default().render(&view).visible;
        let mut runs: Vec<(LineConstructor, EdgeSelection)> =
            vec![(roberts, EdgeSelection::All), (appel, EdgeSelection::All)];
        if name == "fandisk" {
            runs.push((appel, EdgeSelection::Feature { crease_deg: 30.0 }));
        }
        for (m, edges) in runs {
            let method = m(edges);
            if method.domain().violation_in(&view).is_some() {
                continue;
            }
            let (ms, r) = pool.install(|| timed(ctx, || method.render(&view)));
            let all = edges == EdgeSelection::All;
            let error = if all {
                let c = check_lines(&view, &r.lines, &z);
                1.0 - c
                    .soundness()
                    .min(c.hidden_soundness())
                    .min(c.completeness())
            } else {
                let c = check_lines(&view, &r.lines, &z);
                1.0 - c.soundness().min(c.hidden_soundness())
            };
            let counters: Vec<String> = COUNTERS
                .iter()
                .filter_map(|k| r.report.get(k).map(|v| format!("{k} {v}")))
                .collect();
            let target =
                OCC_MS
                    .iter()
                    .find(|o| o.0 == name && o.1 != all)
                    .map_or(String::new(), |o| {
                        format!(
                            "; OpenCASCADE {} ms, {:.1}x faster",
                            o.2,
                            o.2 / ms.max(1e-9)
                        )
                    });
            points.push(Point {
                variant: format!(
                    "{} ({})",
                    method.name(),
                    if all { "all edges" } else { "feature" }
                ),
                setting: format!("{name}: {}{target}", counters.join(", ")),
                x: faces,
                y: ms,
                time_ms: ms,
                error,
            });
        }
    }
    for (name, _, ms) in OCC_MS {
        if let Some(shot) = scene(name, 8)? {
            points.push(Point {
                variant: "target: OpenCASCADE / 20".into(),
                setting: name.into(),
                x: shot.scene.face_count() as f64,
                y: ms / 20.0,
                time_ms: ms / 20.0,
                error: 0.0,
            });
        }
    }
    Ok(Curve {
        id: "lines_time_per_view".into(),
        title: "Hidden lines: time per view, 512x512, one thread".into(),
        reference: "the z-buffer's id map (error = 1 - the least of soundness, hidden soundness and completeness; feature drawings: not completeness)",
        x_label: "faces",
        y_label: "ms per view",
        x_log: true,
        points,
    })
}

/// Back-face removal against the z-buffer on the chamfered cube, by resolution.
pub fn backface_curve(ctx: &Ctx) -> Result<Curve> {
    let sizes: &[u32] = if ctx.quick {
        &[128, 512]
    } else {
        &[128, 256, 512, 1024, 2048]
    };
    let mut points = Vec::new();
    for &size in sizes {
        let shot = testkit::scenes::embedded("chamfer_cube", size, size).expect("embedded");
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        let methods: [(&str, Box<dyn HiddenSurface>); 2] = [
            (
                "convex-backface",
                Box::new(visibility_object::ConvexBackface::default()),
            ),
            ("zbuffer", Box::new(ZBuffer::default())),
        ];
        for (name, m) in methods {
            let (ms, r) = timed(ctx, || m.render(&view));
            let cmp = r.visible.compare(&reference, &view);
            points.push(Point {
                variant: name.into(),
                setting: format!("{size}x{size}"),
                x: f64::from(size * size),
                y: ms,
                time_ms: ms,
                error: cmp.mismatches as f64,
            });
        }
    }
    Ok(Curve {
        id: "convex_backface".into(),
        title: "Back-face removal against the z-buffer: the chamfered cube".into(),
        reference: "ray casting (error = mismatched pixels)",
        x_label: "pixels",
        y_label: "ms per view",
        x_log: true,
        points,
    })
}
