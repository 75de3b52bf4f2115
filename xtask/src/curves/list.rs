//! The curves of the list-priority methods (`cargo xtask bench bsp newell ...`): BSP split
//! statistics per splitter heuristic, the fly-through that shows where a BSP tree's one-time
//! build pays off, the simple depth sort's error against Newell's exact sort, and growth with
//! face count.

use anyhow::Result;
use raster_core::{HiddenSurface, Shot};
use visibility_image::RayCast;
use visibility_list_priority::{Bsp, BspParams, BspTree, Sources};

use crate::curves::vocab::{Ctx, Curve, Point, time_median};

/// A model of ../shared/models at `size` x `size`, or None without them.
fn shared(name: &str, size: u32) -> Result<Option<Shot>> {
    let Some(dir) = crate::scenes::shared_models() else {
        return Ok(None);
    };
    let s = crate::scenes::load_shot(&dir.join(format!("{name}.toml")), size, size)?;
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

/// A render of a view to its visible set.
type RenderFn<'a> = dyn Fn(&raster_core::View<'_>) -> raster_core::VisibleSet + 'a;

/// `frames` cameras circling `shot`'s target about the up axis, at the shot's distance.
fn orbit(shot: &Shot, frames: u32) -> Result<Vec<raster_core::Camera>> {
    let c = &shot.camera;
    let (eye, target, up) = (c.eye(), c.target(), c.up().normalize());
    let arm = eye - target;
    (0..frames)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(frames);
            let q = glam::DQuat::from_axis_angle(up, a);
            Ok(raster_core::Camera::new(
                target + q * arm,
                target,
                c.up(),
                c.projection(),
                c.near(),
                c.far(),
            )?)
        })
        .collect()
}

/// A fly-through: `frames` views circling the bunny and the Cornell box. Cumulative time
/// after each number of views for the z-buffer (nothing to build), Newell's sort (nothing to
/// build, a sort per view), and the BSP tree and octree (built once, then a traversal per
/// view): where the one-time build pays off. Error: mismatched pixels against the z-buffer,
/// summed over the views so far.
pub fn fly_through_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_image::ZBuffer;
    use visibility_list_priority::{Newell, Octree, OctreeParams, OctreeTree};
    let size = if ctx.quick { 256 } else { 512 };
    let frames = if ctx.quick { 20 } else { 100 };
    let mut scenes = vec![(
        "cornell_box".to_owned(),
        testkit::scenes::cornell_box(size, size),
    )];
    if let Some(s) = shared("bunny", size)? {
        scenes.push(("bunny".to_owned(), s));
    }
    let marks: Vec<u32> = [1, 2, 5, 10, 20, 50, 100]
        .into_iter()
        .filter(|&m| m <= frames)
        .collect();
    let mut points = Vec::new();
    for (name, shot) in &scenes {
        let cams = orbit(shot, frames)?;
        let views: Vec<raster_core::View<'_>> = cams
            .iter()
            .map(|c| raster_core::View::new(&shot.scene, c, shot.width, shot.height))
            .collect::<Result<_, _>>()?;
        let refs: Vec<raster_core::VisibleSet> = views
            .iter()
            .map(|v| ZBuffer::default().render(v).visible)
            .collect();
        let sources = Sources::new(&shot.scene);
        let (bsp_build, tree) =
            time_median(1, || BspTree::of_sources(&sources, &BspParams::default()));
        let (oct_build, oct) = time_median(1, || {
            OctreeTree::of_sources(&sources, &OctreeParams::default())
        });
        let bsp = Bsp::default();
        let octree = Octree::default();
        let runs: [(&str, f64, Box<RenderFn<'_>>); 4] = [
            (
                "zbuffer",
                0.0,
                Box::new(|v| ZBuffer::default().render(v).visible),
            ),
            (
                "newell",
                0.0,
                Box::new(|v| Newell::default().render(v).visible),
            ),
            (
                "bsp (built once)",
                bsp_build,
                Box::new(|v| bsp.render_with(v, &sources, &tree).visible),
            ),
            (
                "octree (built once)",
                oct_build,
                Box::new(|v| octree.render_with(v, &sources, &oct).visible),
            ),
        ];
        for (variant, build, run) in &runs {
            let mut total = *build;
            let mut errors = 0u64;
            for (k, v) in views.iter().enumerate() {
                let s = std::time::Instant::now();
                let r = run(v);
                total += s.elapsed().as_secs_f64() * 1e3;
                errors += r.compare(&refs[k], v).mismatches;
                let n = k as u32 + 1;
                if marks.contains(&n) {
                    points.push(Point {
                        variant: format!("{name}: {variant}"),
                        setting: format!("{n} views (build {build:.1} ms)"),
                        x: f64::from(n),
                        y: total,
                        time_ms: total,
                        error: errors as f64,
                    });
                }
            }
        }
    }
    Ok(Curve {
        id: "fly-through".into(),
        title: format!(
            "fly-through: cumulative time over {frames} views circling the scene ({size}x{size})"
        ),
        reference: "the z-buffer of each view (error: mismatched pixels, summed)",
        x_label: "views",
        y_label: "cumulative time (ms)",
        x_log: true,
        points,
    })
}

/// The simple depth sort (each key) against Newell's exact sort: time and mismatched pixels
/// against ray casting, per scene.
pub fn painter_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_list_priority::{DepthKey, DepthSort, Newell};
    let size = if ctx.quick { 128 } else { 256 };
    let mut scenes: Vec<(String, Shot)> = vec![
        (
            "cornell_box".into(),
            testkit::scenes::cornell_box(size, size),
        ),
        (
            "platonic_solids".into(),
            testkit::scenes::embedded("platonic_solids", size, size).expect("embedded"),
        ),
        (
            "cyclic-overlap".into(),
            testkit::scenes::cyclic_overlap(size, size),
        ),
        (
            "interpenetrating-boxes".into(),
            testkit::scenes::interpenetrating_boxes(2, size, size),
        ),
        (
            "random-triangles".into(),
            testkit::scenes::random_triangles(1, 200, size, size),
        ),
    ];
    for n in ["teapot", "bunny_res3"] {
        if let Some(s) = shared(n, size)? {
            scenes.push((n.into(), s));
        }
    }
    let mut points = Vec::new();
    for (name, shot) in &scenes {
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        let mut methods: Vec<(String, Box<dyn HiddenSurface>)> = DepthKey::ALL
            .iter()
            .map(|&key| {
                let m: Box<dyn HiddenSurface> = Box::new(DepthSort {
                    key,
                    ..DepthSort::default()
                });
                (format!("depth-sort ({})", key.name()), m)
            })
            .collect();
        methods.push(("newell".into(), Box::new(Newell::default())));
        for (variant, m) in &methods {
            let (ms, r) = time_median(ctx.repeats, || m.render(&view));
            let err = r.visible.compare(&reference, &view).mismatches as f64;
            points.push(Point {
                variant: variant.clone(),
                setting: name.clone(),
                x: ms,
                y: err + 1.0,
                time_ms: ms,
                error: err,
            });
        }
    }
    Ok(Curve {
        id: "painter-error".into(),
        title: format!("the simple depth sort against Newell's exact sort ({size}x{size})"),
        reference: "raycast (error: mismatched pixels)",
        x_label: "time (ms)",
        y_label: "mismatched pixels + 1",
        x_log: true,
        points,
    })
}

/// Growth with face count (bunny_res4 to the bunny, 512x512; the Cornell box and Spot without
/// ../shared/models): each list-priority method's preprocessing (the BSP tree, the octree, the
/// clusters) and its time per view, beside the z-buffer's.
pub fn list_growth_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_image::ZBuffer;
    use visibility_list_priority::{
        Clusters, DepthSort, Newell, Octree, OctreeParams, OctreeTree, Schumacker,
    };
    let size = if ctx.quick { 256 } else { 512 };
    let mut scenes: Vec<(String, Shot)> = Vec::new();
    let names: &[&str] = if ctx.quick {
        &["bunny_res4", "bunny_res2"]
    } else {
        &["bunny_res4", "bunny_res3", "bunny_res2", "bunny"]
    };
    for n in names {
        if let Some(s) = shared(n, size)? {
            scenes.push(((*n).to_owned(), s));
        }
    }
    if scenes.is_empty() {
        scenes.push((
            "cornell_box".into(),
            testkit::scenes::cornell_box(size, size),
        ));
        scenes.push((
            "spot".into(),
            testkit::scenes::embedded("spot", size, size).expect("embedded"),
        ));
    }
    let mut points = Vec::new();
    for (name, shot) in &scenes {
        let view = shot.view()?;
        let reference = ZBuffer::default().render(&view).visible;
        let tris = shot.scene.triangles().len() as f64;
        let setting = format!("{name} ({tris} triangles)");
        let mut push = |variant: &str, ms: f64, r: &raster_core::VisibleSet| {
            points.push(Point {
                variant: variant.into(),
                setting: setting.clone(),
                x: tris,
                y: ms,
                time_ms: ms,
                error: r.compare(&reference, &view).mismatches as f64,
            });
        };
        for (variant, m) in [
            (
                "zbuffer",
                Box::new(ZBuffer::default()) as Box<dyn HiddenSurface>,
            ),
            ("depth-sort", Box::new(DepthSort::default())),
            ("newell", Box::new(Newell::default())),
        ] {
            let (ms, r) = time_median(ctx.repeats, || m.render(&view));
            push(variant, ms, &r.visible);
        }
        let sources = Sources::new(&shot.scene);
        let (b, tree) = time_median(ctx.repeats.min(2), || {
            BspTree::of_sources(&sources, &BspParams::default())
        });
        let (v, r) = time_median(ctx.repeats, || {
            Bsp::default().render_with(&view, &sources, &tree)
        });
        push("bsp: build", b, &r.visible);
        push("bsp: per view", v, &r.visible);
        let (b, oct) = time_median(ctx.repeats.min(2), || {
            OctreeTree::of_sources(&sources, &OctreeParams::default())
        });
        let (v, r) = time_median(ctx.repeats, || {
            Octree::default().render_with(&view, &sources, &oct)
        });
        push("octree: build", b, &r.visible);
        push("octree: per view", v, &r.visible);
        if Clusters::build(&shot.scene).is_ok() {
            let (b, c) = time_median(ctx.repeats.min(2), || Clusters::build(&shot.scene));
            let c = c?;
            let (v, r) = time_median(ctx.repeats, || Schumacker::default().render_with(&view, &c));
            push("schumacker: build", b, &r.visible);
            push("schumacker: per view", v, &r.visible);
        }
    }
    Ok(Curve {
        id: "list-priority-faces".into(),
        title: format!(
            "list priority: preprocessing and time per view against face count ({size}x{size})"
        ),
        reference: "the z-buffer (error: mismatched pixels against it)",
        x_label: "triangles",
        y_label: "time (ms)",
        x_log: true,
        points,
    })
}

/// The octree's leaf size: fragments, build time and time per view (the bunny at 512x512, or
/// Spot without ../shared/models).
pub fn octree_leaf_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_list_priority::{Octree, OctreeParams, OctreeTree};
    let size = if ctx.quick { 256 } else { 512 };
    let (name, shot) = match shared(if ctx.quick { "bunny_res2" } else { "bunny" }, size)? {
        Some(s) => ("bunny".to_owned(), s),
        None => (
            "spot".to_owned(),
            testkit::scenes::embedded("spot", size, size).expect("embedded"),
        ),
    };
    let view = shot.view()?;
    let reference = RayCast.render(&view).visible;
    let sources = Sources::new(&shot.scene);
    let mut points = Vec::new();
    for leaf in [8usize, 16, 32, 64, 128, 256] {
        let params = OctreeParams {
            leaf_size: leaf,
            ..OctreeParams::default()
        };
        let (b, tree) = time_median(ctx.repeats.min(2), || {
            OctreeTree::of_sources(&sources, &params)
        });
        let m = Octree {
            params,
            ..Octree::default()
        };
        let (v, r) = time_median(ctx.repeats, || m.render_with(&view, &sources, &tree));
        let s = tree.stats();
        points.push(Point {
            variant: name.clone(),
            setting: format!(
                "leaf {leaf}: {} cells, {} fragments, build {b:.1} ms",
                s.cells, s.fragments
            ),
            x: leaf as f64,
            y: v,
            time_ms: b + v,
            error: r.visible.compare(&reference, &view).mismatches as f64,
        });
    }
    Ok(Curve {
        id: "octree-leaf".into(),
        title: format!("octree leaf size against time per view ({name}, {size}x{size})"),
        reference: "raycast (error: mismatched pixels; time ms: build + one view)",
        x_label: "polygons per leaf",
        y_label: "time per view (ms)",
        x_log: true,
        points,
    })
}

/// Schumacker's clusters per scene of its domain: components, clusters, separating planes,
/// fixed priorities; build time against time per view.
pub fn schumacker_curve(ctx: &Ctx) -> Result<Curve> {
    use visibility_list_priority::{Clusters, Schumacker};
    let size = if ctx.quick { 256 } else { 512 };
    let mut scenes: Vec<(String, Shot)> = vec![
        (
            "cornell_box".into(),
            testkit::scenes::cornell_box(size, size),
        ),
        (
            "platonic_solids".into(),
            testkit::scenes::embedded("platonic_solids", size, size).expect("embedded"),
        ),
        (
            "spot".into(),
            testkit::scenes::embedded("spot", size, size).expect("embedded"),
        ),
    ];
    for n in ["bunny_res3", "bunny", "rocker_arm"] {
        if let Some(s) = shared(n, size)? {
            scenes.push((n.into(), s));
        }
    }
    let mut points = Vec::new();
    for (name, shot) in &scenes {
        let Ok(c) = Clusters::build(&shot.scene) else {
            continue;
        };
        let view = shot.view()?;
        let reference = RayCast.render(&view).visible;
        let (b, _) = time_median(ctx.repeats.min(3), || Clusters::build(&shot.scene).is_ok());
        let (v, r) = time_median(ctx.repeats, || Schumacker::default().render_with(&view, &c));
        let s = c.stats();
        points.push(Point {
            variant: "schumacker".into(),
            setting: format!(
                "{name}: {} components, {} clusters ({} broken up), {} planes, {} fixed priorities; by fixed priority {}, by BSP {}",
                s.components,
                s.clusters,
                s.broken,
                s.planes,
                s.fixed,
                r.report.get("clusters_by_fixed_priority").unwrap_or(0),
                r.report.get("clusters_by_bsp").unwrap_or(0)
            ),
            x: b,
            y: v,
            time_ms: b + v,
            error: r.visible.compare(&reference, &view).mismatches as f64,
        });
    }
    Ok(Curve {
        id: "schumacker-clusters".into(),
        title: format!("Schumacker's clusters: build time against time per view ({size}x{size})"),
        reference: "raycast (error: mismatched pixels; time ms: build + one view)",
        x_label: "build time (ms)",
        y_label: "time per view (ms)",
        x_log: true,
        points,
    })
}
