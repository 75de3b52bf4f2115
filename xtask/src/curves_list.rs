//! The curves of the list-priority methods (`cargo xtask bench bsp newell ...`): BSP split
//! statistics per splitter heuristic, the fly-through that shows where a BSP tree's one-time
//! build pays off, the simple depth sort's error against Newell's exact sort, and growth with
//! face count.

use anyhow::Result;
use raster_core::{HiddenSurface, Shot};
use visibility_image::RayCast;
use visibility_list_priority::{Bsp, BspParams, BspTree, Sources};

use crate::curves::{Ctx, Curve, Point, time_median};

/// A model of ../shared/models at `size` x `size`, or None without them.
fn shared(name: &str, size: u32) -> Result<Option<Shot>> {
    let Some(dir) = crate::scenes::shared_models() else {
        return Ok(None);
    };
    let mut s = raster_io::load_scene(&dir.join(format!("{name}.toml")))?.shot;
    s.width = size;
    s.height = size;
    Ok(Some(s))
}

/// BSP splitter presets x scene (teapot, bunny, fandisk, the Cornell box): fragments per
/// polygon against build time, with the tree's nodes, depth and splits, the time of one view
/// with the built tree and its mismatches against ray casting.
pub fn bsp_split_curve(ctx: &Ctx) -> Result<Curve> {
    let size = if ctx.quick { 256 } else { 512 };
    let mut scenes = vec![(
        "cornell_box".to_owned(),
        testkit::scenes::cornell_box(size, size),
    )];
    let names: &[&str] = if ctx.quick {
        &["teapot", "fandisk"]
    } else {
        &["teapot", "fandisk", "bunny"]
    };
    for n in names {
        if let Some(s) = shared(n, size)? {
            scenes.push(((*n).to_owned(), s));
        }
    }
    let mut points = Vec::new();
    for (name, shot) in &scenes {
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        let sources = Sources::new(&shot.scene);
        for (preset, params) in BspParams::PRESETS {
            let (build_ms, tree) = time_median(ctx.repeats.min(2), || {
                BspTree::of_sources(&sources, &params)
            });
            let bsp = Bsp {
                params,
                ..Bsp::default()
            };
            let (view_ms, r) = time_median(ctx.repeats, || bsp.render_with(&view, &sources, &tree));
            let s = tree.stats();
            points.push(Point {
                variant: name.clone(),
                setting: format!(
                    "{preset}: {} polygons, {} nodes, depth {}, {} splits, {} fragments",
                    s.polygons, s.nodes, s.depth, s.splits, s.fragments
                ),
                x: s.fragments as f64 / s.polygons.max(1) as f64,
                y: build_ms,
                time_ms: view_ms,
                error: r.visible.compare(&reference, &view).mismatches as f64,
            });
        }
    }
    Ok(Curve {
        id: "bsp-splits".into(),
        title: format!(
            "BSP splitter heuristics: fragments per polygon against build time ({size}x{size} views)"
        ),
        reference: "raycast (error: mismatched pixels; time ms: one view with the built tree)",
        x_label: "fragments per polygon",
        y_label: "build time (ms)",
        x_log: false,
        points,
    })
}
