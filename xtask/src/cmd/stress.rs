//! `cargo xtask stress`: the numerical stability suite. Every registered method on every
//! case, compared with its reference ([`Method::verify_reference`]: a method of other
//! visibility code, rendered on the case's reference shot); a table of case x method, and a
//! non-zero exit where
//! a method fails a case inside its domain. Register a new method's cases in [`Method`] (its
//! domain decides where it must pass).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use glam::{DVec3, Vec3};
use indicatif::{ProgressBar, ProgressStyle};
use raster_core::{BACKGROUND, Camera, HiddenSurface, Shot, View, VisibleSet};
use visibility_image::RayCast;

use crate::cmd::lines::LineRow;
use crate::registry::line_method::LineMethod;
use crate::registry::method::Method;

/// Arguments of `stress`.
#[derive(Debug, clap::Args)]
pub struct StressArgs {
    /// Only these methods.
    methods: Vec<Method>,
    /// Only these hidden-line methods (default: all, unless methods are given).
    #[arg(long, value_enum, value_delimiter = ',')]
    lines: Vec<LineMethod>,
    /// Skip the largest resolutions (8192 x 8192).
    #[arg(long)]
    quick: bool,
    /// Output folder for the report (default: target/stress).
    #[arg(long)]
    out: Option<PathBuf>,
}

struct Row {
    case: String,
    method: String,
    reference: String,
    equal: u64,
    ties: u64,
    mismatches: u64,
    error: f64,
    status: String,
    pass: bool,
}

impl Row {
    /// The row of `method` on `case`: nothing compared yet, passing, no status.
    fn new(case: String, method: String) -> Row {
        Row {
            case,
            method,
            reference: String::new(),
            equal: 0,
            ties: 0,
            mismatches: 0,
            error: 0.0,
            status: String::new(),
            pass: true,
        }
    }
}

/// A case: a shot to render and the shot (same image) whose ray-cast visible set it must match.
struct Case {
    name: String,
    shot: Shot,
    reference: Option<Shot>,
    note: String,
    /// Why the line check does not apply, if it does not.
    no_lines: Option<&'static str>,
}

fn grid_base(w: u32, h: u32) -> Shot {
    // Coordinates on a 1/16 grid: adding 1e3 or 1e6 is exact in f32.
    let mut s = testkit::scenes::interpenetrating_boxes(5, w, h);
    s.scene = s
        .scene
        .map_positions(|p| (p * 8.0 * 16.0).round() / 16.0)
        .expect("valid");
    s.camera = Camera::new(
        DVec3::new(8.0, 12.0, 32.0),
        DVec3::ZERO,
        DVec3::Y,
        raster_core::Projection::Perspective { fovy_deg: 40.0 },
        12.0,
        56.0,
    )
    .expect("valid");
    s
}

fn transformed(base: &Shot, scale: f32, offset: f32) -> Shot {
    let c = &base.camera;
    let (s, o) = (f64::from(scale), DVec3::splat(f64::from(offset)));
    let camera = Camera::new(
        c.eye() * s + o,
        c.target() * s + o,
        c.up(),
        match c.projection() {
            raster_core::Projection::Orthographic { height } => {
                raster_core::Projection::Orthographic { height: height * s }
            }
            p => p,
        },
        c.near() * s,
        c.far() * s,
    )
    .expect("valid");
    Shot {
        scene: base
            .scene
            .map_positions(|p| p * scale + Vec3::splat(offset))
            .expect("valid"),
        camera,
        ..base.clone()
    }
}

/// A case with the line check.
fn case(name: String, shot: Shot, reference: Option<Shot>, note: &str) -> Case {
    Case {
        name,
        shot,
        reference,
        note: note.into(),
        no_lines: None,
    }
}

/// Every case, in table order.
fn cases(quick: bool) -> Vec<Case> {
    let mut v = transformed_cases();
    v.extend(degenerate_cases());
    v.extend(extreme_cases());
    v.extend(resolution_cases(quick));
    v
}

/// Translated and scaled scenes against ray casting of the untransformed scene: the boxes on
/// a grid, and one closed convex object (the domain of back-face removal).
fn transformed_cases() -> Vec<Case> {
    let mut v = Vec::new();
    let base = grid_base(192, 192);
    for (label, scale, offset) in [
        ("translate 1e3", 1.0, 1e3),
        ("translate 1e6", 1.0, 1e6),
        ("scale 1e-4", 1e-4, 0.0),
        ("scale 1e4", 1e4, 0.0),
    ] {
        v.push(case(
            label.into(),
            transformed(&base, scale, offset),
            Some(base.clone()),
            "against ray casting of the untransformed scene",
        ));
    }
    // One closed convex object (the domain of back-face removal), on the same grid.
    let single = {
        let mut b = raster_core::SceneBuilder::new();
        let m = b.material(raster_core::Material::default());
        testkit::meshes::add_transformed_box(&mut b, Vec3::splat(-3.0), Vec3::splat(3.0), m, |p| {
            // A sheared box: faces at every slope, corners on the 1/16 grid.
            Vec3::new(p.x + p.y / 2.0, p.y, p.z - p.x / 4.0)
        });
        Shot {
            scene: b.build().expect("valid"),
            ..base.clone()
        }
    };
    for (label, scale, offset) in [("translate 1e6", 1.0, 1e6), ("scale 1e-4", 1e-4, 0.0)] {
        v.push(case(
            format!("one convex object, {label}"),
            transformed(&single, scale, offset),
            Some(single.clone()),
            "against ray casting of the untransformed scene",
        ));
    }
    v
}

/// Degenerate and borderline input: zero-area faces, slivers, vertices and edges on pixel
/// centres, a near/far crossing, far/near ratios.
fn degenerate_cases() -> Vec<Case> {
    let mut v = Vec::new();
    let (deg, n) = testkit::stress::degenerate_faces(128, 128);
    v.push(case(
        "degenerate faces".into(),
        deg,
        None,
        &format!("{n} zero-area faces: skipped and counted"),
    ));
    for w in [1e-4, 1e-2] {
        v.push(Case {
            no_lines: Some("faces narrower than a pixel, which no id map shows"),
            ..case(
                format!("slivers {w:.0e} px"),
                testkit::stress::slivers(w, 192, 192),
                None,
                "",
            )
        });
    }
    v.push(case(
        "vertices and edges on pixel centres".into(),
        testkit::scenes::edges_through_centres(128, 128),
        None,
        "",
    ));
    v.push(case(
        "near/far crossing, grazing".into(),
        testkit::scenes::near_far_crossing(192, 144),
        None,
        "",
    ));
    for r in [1e3, 1e5, 1e7] {
        v.push(case(
            format!("far/near {r:.0e}"),
            testkit::stress::far_near_ratio(r, 192, 192),
            None,
            "",
        ));
    }
    v
}

/// The extremes: coordinates up to the f32 limit beside tiny triangles, far planes at 1e30
/// and at infinity, a near plane at 1e-6, a floor crossing the near plane at a grazing angle
/// from behind the eye.
fn extreme_cases() -> Vec<Case> {
    let mut v = Vec::new();
    for huge in [1e20f32, 1e30, 3e38] {
        v.push(case(
            format!("coordinates {huge:.0e}, far 1e30"),
            testkit::stress::extreme_triangles(huge, 1e30, 128, 128),
            None,
            "a huge, an ordinary and a tiny (1e-38) triangle",
        ));
    }
    for (near, far) in [(1e-6, 1e6), (0.5, 1e30), (0.5, f64::INFINITY)] {
        v.push(case(
            format!("near {near:.0e}, far {far:.0e}"),
            testkit::stress::clip_planes(near, far, 160, 120),
            None,
            "",
        ));
        v.push(case(
            format!("grazing near crossing, near {near:.0e}, far {far:.0e}"),
            testkit::stress::grazing_near(near, far, 160, 120),
            None,
            "a floor from behind the eye, 1e-3 below it",
        ));
    }
    v
}

/// The Cornell box from 1 x 1 to 4096 x 2160 (and 8192 x 8192 unless `quick`).
fn resolution_cases(quick: bool) -> Vec<Case> {
    let mut sizes = vec![
        (1, 1),
        (2, 3),
        (7, 5),
        (333, 197),
        (1024, 1024),
        (4096, 2160),
    ];
    if !quick {
        sizes.push((8192, 8192));
    }
    sizes
        .into_iter()
        .map(|(w, h)| Case {
            no_lines: (w * h == 1).then_some("an image of one pixel has no id boundaries"),
            ..case(
                format!("resolution {w}x{h}"),
                testkit::scenes::cornell_box(w, h),
                None,
                "",
            )
        })
        .collect()
}

fn compare(result: &VisibleSet, reference: &VisibleSet, view: &View<'_>) -> (u64, u64, u64, f64) {
    let c = result.compare(reference, view);
    let covered = reference.covered().max(1);
    (
        c.equal,
        c.ties(),
        c.mismatches,
        c.mismatches as f64 / covered as f64,
    )
}

/// Smallest gap (relative to the depth) at which `m` still shows the front face of a nearly
/// coplanar pair everywhere outside edge ties; and whether every gap above the tie band was
/// resolved.
fn smallest_gap(m: &dyn HiddenSurface) -> (Option<f64>, bool) {
    let mut smallest = None;
    let mut ok_above_band = true;
    for k in 1..=12 {
        let gap = 10f64.powi(-k);
        let (shot, front) = testkit::stress::coplanar_pair(gap, 96, 96);
        let view = shot.view().expect("valid");
        let r = m.render(&view).visible;
        // Truth, analytically: the front face wherever it covers the centre.
        let resolved = r.ids().as_slice().iter().enumerate().all(|(i, &id)| {
            let (x, y) = ((i % 96) as u32, (i / 96) as u32);
            let p = glam::DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let truth = if raster_core::visible::face_depth(&view, front, p).is_finite() {
                front
            } else if raster_core::visible::face_depth(&view, 0, p).is_finite() {
                0
            } else {
                BACKGROUND
            };
            id == truth
                || raster_core::visible::classify_difference(&view, x, y, id, truth)
                    == Some(raster_core::TieKind::Edge)
        });
        if resolved {
            smallest = Some(gap);
        } else if gap >= raster_core::visible::DEPTH_TOLERANCE {
            ok_above_band = false;
        }
    }
    (smallest, ok_above_band)
}

/// What a run collects: a row per case and surface method (and per refusal and coplanar
/// failure), the line rows, and the cases' notes.
#[derive(Default)]
struct Results {
    rows: Vec<Row>,
    line_rows: Vec<LineRow>,
    notes: Vec<String>,
}

/// Runs `stress`: choose the methods, run every case, then the refusals beyond the supported
/// range and the coplanar gaps; print the tables, write the report and decide the exit code.
pub fn run(a: &StressArgs) -> Result<ExitCode> {
    let (methods, line_methods) = crate::cmd::lines::chosen_methods(&a.methods, &a.lines);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| crate::scenes::root().join("target").join("stress"));
    let cases = cases(a.quick);
    let bar = ProgressBar::new((cases.len() * methods.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").expect("template"));
    let mut results = Results::default();
    for c in &cases {
        run_case(c, &methods, &line_methods, &bar, &mut results)?;
    }
    results.rows.extend(refusals());
    let gaps = coplanar_gaps(&methods, &bar, &mut results.rows);
    bar.finish_and_clear();
    let table = table(&results.rows);
    let lines_table = crate::cmd::lines::table(&results.line_rows);
    let report = report(&results.notes, &table, &gaps, &lines_table);
    out_raw!("{table}\n{gaps}\n{lines_table}");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let p = out.join("report.md");
    raster_io::write_atomic(&p, report.as_bytes())?;
    Ok(summary(&results, &p))
}

/// The reference renders of one case, each made once when a row first needs it.
struct References<'v> {
    view: &'v View<'v>,
    done: Vec<(Method, VisibleSet)>,
}

impl References<'_> {
    /// The visible set of `m` on the reference view.
    fn get(&mut self, m: Method) -> &VisibleSet {
        let i = match self.done.iter().position(|(d, _)| *d == m) {
            Some(i) => i,
            None => {
                let v = m.instance().render(self.view).visible;
                self.done.push((m, v));
                self.done.len() - 1
            }
        };
        &self.done[i].1
    }
}

/// Case `c`: every method against its reference ([`Method::verify_reference`], a method of
/// other visibility code) on the reference shot, then the line methods.
fn run_case(
    c: &Case,
    methods: &[Method],
    line_methods: &[LineMethod],
    bar: &ProgressBar,
    results: &mut Results,
) -> Result<()> {
    bar.set_message(c.name.clone());
    let view = c.shot.view().with_context(|| c.name.clone())?;
    let ref_shot = c.reference.as_ref().unwrap_or(&c.shot);
    let ref_view = ref_shot.view()?;
    let mut refs = References {
        view: &ref_view,
        done: Vec::new(),
    };
    if !c.note.is_empty() {
        results.notes.push(format!("{}: {}", c.name, c.note));
    }
    for &m in methods {
        results
            .rows
            .push(method_row(c, m, &view, ref_shot, &mut refs));
        bar.inc(1);
    }
    // The line methods, drawing every edge, against f64 ray casting of the same view
    // (the line check needs the depths of the scene as drawn).
    if let Some(why) = c.no_lines {
        results
            .line_rows
            .extend(unchecked_line_rows(c, why, &view, line_methods));
    } else if !line_methods.is_empty() {
        bar.set_message(format!("{} lines", c.name));
        let visible = |v: &View<'_>| RayCast.render(v).visible;
        results.line_rows.extend(crate::cmd::lines::check(
            &c.name,
            &view,
            line_methods,
            &visible,
        ));
    }
    Ok(())
}

/// Method `m` on case `c` (its `view`) against its reference rendered on the reference shot:
/// skipped outside its domain or where too costly; a panic fails.
fn method_row(
    c: &Case,
    m: Method,
    view: &View<'_>,
    ref_shot: &Shot,
    refs: &mut References<'_>,
) -> Row {
    // What verify runs: the octree forced to divide (`Method::instance_for`).
    let method = m.instance_for(&c.shot.scene);
    let mut row = Row::new(c.name.clone(), m.name().into());
    let reference_method = m.verify_reference(ref_shot);
    row.reference = reference_method.name().into();
    if let Some(req) = method.violation(view) {
        row.status = format!("outside domain ({req})");
    } else if let Some(why) = m.too_costly(&c.shot) {
        row.status = format!("skipped: too slow ({why})");
    } else {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| method.render(view)));
        match r {
            Ok(r) => {
                let ref_view = refs.view;
                let (e, t, mm, err) = compare(&r.visible, refs.get(reference_method), ref_view);
                (row.equal, row.ties, row.mismatches, row.error) = (e, t, mm, err);
                // Approximate methods are measured, never failed (as in verify); a method
                // that handed the view to another method fails whatever it matched.
                let fell_back = r.report.fell_back();
                let clip_failed = r.report.clip_failed();
                row.pass = (mm == 0 || !method.exact()) && !fell_back && !clip_failed;
                let skipped =
                    r.report.get("degenerate").unwrap_or(0) + r.report.get("empty").unwrap_or(0);
                row.status = if fell_back {
                    "FAIL: fell back to another method".into()
                } else if clip_failed {
                    "FAIL: region operations failed (clip_failures)".into()
                } else if mm == 0 {
                    "ok".into()
                } else if row.pass {
                    "approximate (reported, not failed)".into()
                } else {
                    "FAIL".into()
                };
                if skipped > 0 {
                    row.status += &format!(" ({skipped} degenerate/empty triangles skipped)");
                }
            }
            Err(_) => {
                row.pass = false;
                row.status = "FAIL: panicked".into();
            }
        }
    }
    row
}

/// The line rows of a case outside the line check (`why`): each line method only run, and
/// failed where it panics.
fn unchecked_line_rows(
    c: &Case,
    why: &str,
    view: &View<'_>,
    line_methods: &[LineMethod],
) -> Vec<LineRow> {
    line_methods
        .iter()
        .map(|&m| {
            let method = m.instance(raster_core::EdgeSelection::All);
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                method.render_checked(view)
            }));
            LineRow {
                scene: c.name.clone(),
                method: m.name().into(),
                size: (view.width(), view.height()),
                check: None,
                visible_px: 0.0,
                hidden_px: 0.0,
                ms: 0.0,
                pass: r.is_ok(),
                status: match r {
                    Ok(Ok(_)) => format!("ran; not checked: {why}"),
                    Ok(Err(e)) => format!("skipped: {e}"),
                    Err(_) => "FAIL: panicked".into(),
                },
            }
        })
        .collect()
}

/// Input beyond the supported range, refused with a clear error (a row each, failed where
/// it is accepted): resolutions beyond the caps, a camera eye at 1e39, an OBJ coordinate at
/// 1e39.
fn refusals() -> Vec<Row> {
    let refused = |case: String, result: std::result::Result<(), String>| {
        let (status, pass) = match result {
            Err(e) => (format!("refused: {e}"), true),
            Ok(()) => ("FAIL: accepted".to_owned(), false),
        };
        Row {
            status,
            pass,
            ..Row::new(case, "(all)".into())
        }
    };
    let mut rows = Vec::new();
    // Resolution caps: requests beyond them are refused with a clear error.
    for (w, h) in [(16385, 16), (8193, 8193), (0, 5)] {
        let s = testkit::scenes::cornell_box(w, h);
        let r = s.view().map(|_| ()).map_err(|e| e.to_string());
        rows.push(refused(format!("resolution {w}x{h}"), r));
    }
    // Beyond the supported range: refused with a clear error.
    let cam = testkit::scenes::cornell_box(8, 8).camera;
    let camera = Camera::new(
        DVec3::new(1e39, 0.0, 0.0),
        cam.target(),
        cam.up(),
        cam.projection(),
        cam.near(),
        cam.far(),
    );
    let r = camera.map(|_| ()).map_err(|e| e.to_string());
    rows.push(refused("camera eye at 1e39".into(), r));
    let obj = "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n";
    let mut b = raster_core::SceneBuilder::new();
    let src = raster_io::Memory::new().with("far.obj", obj);
    let loaded = raster_io::load_obj(&src, std::path::Path::new("far.obj"), &mut b);
    let r = loaded.map(|_| ()).map_err(|e| e.to_string());
    rows.push(refused("OBJ coordinate 1e39".into(), r));
    rows
}

/// Nearly coplanar stacks: the table of the smallest gap each method (and each of its knob
/// variants) resolves; a failed row into `rows` for a default configuration of an exact
/// method that leaves a gap above the tie band unresolved.
fn coplanar_gaps(methods: &[Method], bar: &ProgressBar, rows: &mut Vec<Row>) -> String {
    let mut gaps =
        String::from("| method | smallest gap resolved (relative to depth) |\n|---|---:|\n");
    let mut gap_methods: Vec<(String, Box<dyn HiddenSurface>)> = methods
        .iter()
        .map(|m| (m.name().to_owned(), m.instance()))
        .collect();
    for m in methods {
        gap_methods.extend(m.variants());
    }
    for (name, m) in &gap_methods {
        bar.set_message(format!("coplanar gaps {name}"));
        let (g, ok) = smallest_gap(m.as_ref());
        let _ = writeln!(
            gaps,
            "| {name} | {} |",
            g.map_or("none".into(), |g| format!("{g:.0e}"))
        );
        // Only the default configurations of registered exact methods must resolve every
        // gap above the tie band; the storage variants and approximations are reported.
        if !ok && !name.contains('(') && m.exact() {
            rows.push(Row {
                mismatches: 1,
                status: "FAIL: a gap above the tie band was not resolved".into(),
                pass: false,
                ..Row::new("coplanar stack".into(), name.clone())
            });
        }
    }
    gaps
}

/// The Markdown table of case x method.
fn table(rows: &[Row]) -> String {
    let mut table = String::from(
        "| case | method | reference | equal | ties | mismatches | error | status |\n|---|---|---|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            table,
            "| {} | {} | {} | {} | {} | {} | {:.2e} | {} |",
            r.case, r.method, r.reference, r.equal, r.ties, r.mismatches, r.error, r.status
        );
    }
    table
}

/// The report: the machine, the notes, the case table, the coplanar gaps and the line table.
fn report(notes: &[String], table: &str, gaps: &str, lines_table: &str) -> String {
    format!(
        "# cargo xtask stress\n\nMachine: {}. Reference: per method, a method of other visibility code (rasterizers against ray casting; ray casting and the ray tracer's primary rays against brute force, or the z-buffer where brute force is too slow; brute force against ray casting). error = mismatches / covered pixels.\n\n{}\n\n{table}\n## Nearly coplanar faces\n\n{gaps}\n## Hidden lines (every edge, against f64 ray casting of the same view; at least {} each)\n\n{lines_table}",
        crate::cmd::bench::machine(),
        notes
            .iter()
            .map(|n| format!("- {n}"))
            .collect::<Vec<_>>()
            .join("\n"),
        crate::cmd::lines::THRESHOLD
    )
}

/// Prints the counts and the report's path `p`; failure on any failed row.
fn summary(results: &Results, p: &Path) -> ExitCode {
    let failed = results.rows.iter().filter(|r| !r.pass).count()
        + results.line_rows.iter().filter(|r| !r.pass).count();
    out!(
        "{} rows, {} line rows, {failed} failed",
        results.rows.len(),
        results.line_rows.len()
    );
    out!("wrote {}", p.display());
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
