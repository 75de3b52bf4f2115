//! `cargo xtask verify`: every registered method on every scene of the suite, within its
//! domain, compared with its reference ([`Method::verify_reference`]: a method of other
//! visibility code, so rasterizers against ray casting, ray casting and the ray tracer's
//! primary rays against brute force or the z-buffer); the CSG methods also against
//! testkit's closed-form oracle wherever the operands are convex (`csg-oracle` rows); section
//! views (`obuffer-section` rows: the O-buffer's per-pixel section of each scene against the
//! z-buffer and ray casting on the geometrically sectioned scene, six planes per scene, and
//! every method on each core scene cut by the plane towards the eye, `SCENE-section-eye`); a
//! table, diff images for mismatches, and a non-zero exit on any mismatch.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use raster_core::{Report, View, VisibleSet};

use crate::cmd::lines::LineRow;
use crate::registry::line_method::LineMethod;
use crate::registry::method::Method;
use crate::scenes::{NamedShot, core_suite, resolve, shared_models, shared_scene_files};

/// Arguments of `verify`.
#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// Scene files or embedded model names (default: the whole suite).
    scenes: Vec<String>,
    /// Only these methods.
    #[arg(long, value_enum, value_delimiter = ',')]
    methods: Vec<Method>,
    /// Only these hidden-line methods (default: all, unless `--methods` is given), checked
    /// against the z-buffer's visible set and against one another.
    #[arg(long, value_enum, value_delimiter = ',')]
    lines: Vec<LineMethod>,
    /// Size of the generated scenes.
    #[arg(long, default_value_t = 256)]
    size: u32,
    /// Override every scene's image size (WxH).
    #[arg(long, value_parser = parse_size)]
    resolution: Option<(u32, u32)>,
    /// Where diff images and the report go (default: out/verify).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once('x').ok_or("expected WxH")?;
    Ok((
        w.parse().map_err(|e| format!("{e}"))?,
        h.parse().map_err(|e| format!("{e}"))?,
    ))
}

/// A scene to load when its turn comes (the shared models are large).
enum Pending {
    Ready(Box<NamedShot>),
    File(PathBuf),
}

struct Row {
    scene: String,
    method: &'static str,
    reference: &'static str,
    status: String,
    equal: u64,
    ties: u64,
    mismatches: u64,
    ms: f64,
    /// A scene of the core suite (`scenes::core_suite`), where the minimum runs are counted.
    core: bool,
}

/// What a run collects: a row per scene and surface method, the line rows, and the files
/// written.
#[derive(Default)]
struct Results {
    /// Whether the whole suite ran (no scenes named): only then do minimum runs apply.
    full: bool,
    rows: Vec<Row>,
    line_rows: Vec<LineRow>,
    written: Vec<PathBuf>,
    /// Methods that ran on fewer core scenes than they must.
    too_few: Vec<&'static str>,
}

/// Runs `verify`: choose the methods, gather the suite, verify each scene as it is loaded,
/// then print the table, write the report and decide the exit code.
pub fn run(a: &VerifyArgs) -> Result<ExitCode> {
    let (methods, line_methods) = crate::cmd::lines::chosen_methods(&a.methods, &a.lines);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| crate::scenes::out_dir().join("verify"));
    let (pending, notes, core) = suite(a)?;
    for n in &notes {
        out!("{n}");
    }
    let bar = ProgressBar::new((pending.len() * methods.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").expect("template"));
    let mut results = Results {
        full: a.scenes.is_empty(),
        ..Results::default()
    };
    let (width, height) = a.resolution.unzip();
    for (i, p) in pending.into_iter().enumerate() {
        let s = load(p, &bar)?.sized(width, height);
        verify_scene(
            &s,
            i < core,
            &methods,
            &line_methods,
            &out,
            &bar,
            &mut results,
        )?;
        // Every method on a core scene cut by the plane towards the eye (the sectioned scene
        // is an ordinary scene: its own domain decides which methods run).
        if i < core
            && let Some(cut) = sectioned_eye(&s)
        {
            bar.inc_length(methods.len() as u64);
            verify_scene(&cut, false, &methods, &[], &out, &bar, &mut results)?;
        }
    }
    // On a full run, two families of extra scenes: the dense polygon stacks for every method
    // but those left out of them (and the line methods), and the boolean operations of
    // testkit's oracle scenes (union, intersection and difference of boxes, of a slab and a
    // sphere, a bore, the eye inside an operand) for the CSG methods, each also against the
    // closed-form oracle.
    if results.full {
        let pick = |keep: &dyn Fn(Method) -> bool| -> Vec<Method> {
            methods.iter().copied().filter(|&m| keep(m)).collect()
        };
        let families = [
            (
                testkit::scenes::dense(a.size, a.size),
                pick(&|m| !NOT_ON_DENSE.contains(&m)),
                &line_methods[..],
            ),
            (
                testkit::scenes::csg_cases(a.size, a.size),
                pick(&|m| matches!(m, Method::OBufferCsg | Method::RayCastCsg)),
                &[][..],
            ),
        ];
        for (cases, surface, lines) in families {
            if surface.is_empty() && lines.is_empty() {
                continue;
            }
            for c in cases {
                let s = NamedShot {
                    name: c.name,
                    shot: c.shot,
                }
                .sized(width, height);
                bar.inc_length(surface.len() as u64);
                verify_scene(&s, false, &surface, lines, &out, &bar, &mut results)?;
            }
        }
    }
    bar.finish_and_clear();
    let per_method = per_method(&methods, &results);
    let table = format!(
        "{}\n{}",
        table(&results.rows, &results.line_rows),
        per_method.text
    );
    results.too_few = per_method.too_few;
    out_raw!("{table}");
    let report = write_report(&out, &notes, &table)?;
    results.written.push(report);
    Ok(summary(&results))
}

/// The scenes to verify, with notes on where they came from: those named, or the embedded
/// models at their own scene size, the generated cases at `--size` and the scene files of
/// ../shared/models where present.
fn suite(a: &VerifyArgs) -> Result<(Vec<Pending>, Vec<String>, usize)> {
    let mut pending: Vec<Pending> = Vec::new();
    let mut notes = Vec::new();
    if !a.scenes.is_empty() {
        for s in &a.scenes {
            pending.push(Pending::Ready(Box::new(resolve(s)?)));
        }
        return Ok((pending, notes, 0));
    }
    let core_scenes = core_suite(a.size);
    let core = core_scenes.len();
    notes.push(format!(
        "the dense polygon stacks (testkit::scenes::dense) are verified for every method but {}; the boolean operations of testkit::scenes::csg_cases for the CSG methods, against each other and the closed-form oracle",
        NOT_ON_DENSE
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    pending.extend(core_scenes.into_iter().map(|s| Pending::Ready(Box::new(s))));
    match shared_models() {
        Some(dir) => {
            let files = shared_scene_files()?;
            notes.push(format!(
                "added {} scenes from {}",
                files.len(),
                dir.display()
            ));
            pending.extend(files.into_iter().map(Pending::File));
        }
        None => notes.push(
            "../shared/models is not present: verifying the embedded and generated scenes only"
                .into(),
        ),
    }
    Ok((pending, notes, core))
}

/// What [`per_method`] found: the text, and the methods that ran on fewer core scenes than
/// they must.
struct PerMethod {
    text: String,
    too_few: Vec<&'static str>,
}

/// Per method: its runs and skips (with their reasons) over the whole run, and on a full
/// suite its runs on the core scenes against [`Method::min_core_runs`]: a method that a
/// domain check or a cost limit keeps off scenes it should handle fails.
fn per_method(methods: &[Method], results: &Results) -> PerMethod {
    let mut text = String::from(
        "## Runs and skips per method\n\n| method | runs | core runs | at least | skips (reasons) |\n|---|---:|---:|---:|---|\n",
    );
    let mut too_few = Vec::new();
    for &m in methods {
        let rows: Vec<&Row> = results
            .rows
            .iter()
            .filter(|r| r.method == m.name() && r.reference != ORACLE)
            .collect();
        let ran = |r: &&&Row| !r.status.starts_with("skipped");
        let runs = rows.iter().filter(ran).count();
        let core_runs = rows.iter().filter(|r| r.core).filter(ran).count();
        let mut reasons: Vec<(String, usize)> = Vec::new();
        for r in rows.iter().filter(|r| r.status.starts_with("skipped")) {
            let why = r.status.trim_start_matches("skipped: ");
            // Cost limits differ in their figures only: one group.
            let why = if why.starts_with("too slow") {
                "too slow (past its cost limit)".to_owned()
            } else {
                why.to_owned()
            };
            match reasons.iter_mut().find(|(w, _)| *w == why) {
                Some(e) => e.1 += 1,
                None => reasons.push((why, 1)),
            }
        }
        let skips = reasons
            .iter()
            .map(|(w, n)| format!("{n} {w}"))
            .collect::<Vec<_>>()
            .join("; ");
        let min = m.min_core_runs();
        let short = results.full && core_runs < min;
        if short {
            too_few.push(m.name());
        }
        let _ = writeln!(
            text,
            "| {} | {runs} | {} | {min} | {} |",
            m.name(),
            if results.full {
                core_runs.to_string()
            } else {
                "–".into()
            },
            if skips.is_empty() {
                "none".into()
            } else {
                skips
            }
        );
    }
    PerMethod { text, too_few }
}

/// The scene of `p`, loaded now where it is a file.
fn load(p: Pending, bar: &ProgressBar) -> Result<NamedShot> {
    Ok(match p {
        Pending::Ready(s) => *s,
        Pending::File(f) => {
            bar.set_message(format!("loading {}", f.display()));
            NamedShot::load(&f)?
        }
    })
}

/// Every render of one scene, kept: a method that is another's reference is rendered once,
/// timed where it is first needed.
struct Renders<'v, 's> {
    name: &'v str,
    view: &'v View<'s>,
    bar: &'v ProgressBar,
    /// The method, its visible set, its time (ms) and its report.
    done: Vec<(Method, VisibleSet, f64, Report)>,
}

impl Renders<'_, '_> {
    /// The index in `done` of `m`'s render, rendered now where it has not run yet.
    fn get(&mut self, m: Method) -> usize {
        if let Some(i) = self.done.iter().position(|r| r.0 == m) {
            return i;
        }
        self.bar.set_message(format!("{} {}", self.name, m.name()));
        let t = Instant::now();
        let r = m.instance_for(self.view.scene()).render(self.view);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        self.done.push((m, r.visible, ms, r.report));
        self.done.len() - 1
    }
}

/// Every method on scene `s` against its reference, then the line methods against the
/// z-buffer's visible set: their rows into `results`, diff images of mismatches into `out`.
#[allow(clippy::too_many_arguments)]
fn verify_scene(
    s: &NamedShot,
    core: bool,
    methods: &[Method],
    line_methods: &[LineMethod],
    out: &Path,
    bar: &ProgressBar,
    results: &mut Results,
) -> Result<()> {
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    // Scene traits are computed once per scene; keep that out of the methods' times.
    let _ = s.shot.scene.traits();
    let mut renders = Renders {
        name: &s.name,
        view: &view,
        bar,
        done: Vec::new(),
    };
    for &m in methods {
        bar.set_message(format!("{} {}", s.name, m.name()));
        let mut row = verify_method(s, m, &mut renders, out, &mut results.written)?;
        row.core = core;
        let ran = !row.status.starts_with("skipped");
        results.rows.push(row);
        if ran
            && matches!(m, Method::OBufferCsg | Method::RayCastCsg)
            && let Some(row) = against_oracle(s, m, &mut renders, out, &mut results.written)?
        {
            results.rows.push(row);
        }
        bar.inc(1);
    }
    if methods.contains(&Method::ZBuffer)
        && let Some(row) = shadow_row(s, &mut renders)
    {
        results.rows.push(row);
    }
    if methods.contains(&Method::OBuffer)
        && s.shot.scene.csg().is_none()
        && !s.name.contains("-section-")
    {
        bar.set_message(format!("{} sections", s.name));
        for (plane_name, plane) in testkit::scenes::section_planes(&s.shot) {
            results.rows.extend(section_rows(
                s,
                plane_name,
                &plane,
                out,
                &mut results.written,
            )?);
        }
    }
    if !line_methods.is_empty() {
        bar.set_message(format!("{} lines", s.name));
        let z = |v: &View<'_>| Method::ZBuffer.instance().render(v).visible;
        results
            .line_rows
            .extend(crate::cmd::lines::check(&s.name, &view, line_methods, &z));
    }
    Ok(())
}

/// Method `m` on scene `s` against its reference, where it is inside its domain and not too
/// costly: its row, and the diff image of a mismatch written into `out` (its path into
/// `written`).
fn verify_method(
    s: &NamedShot,
    m: Method,
    renders: &mut Renders<'_, '_>,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Row> {
    let view = renders.view;
    let method = m.instance_for(&s.shot.scene);
    let reference_method = m.verify_reference(&s.shot);
    let mut row = Row {
        scene: s.name.clone(),
        method: m.name(),
        reference: reference_method.name(),
        status: String::new(),
        equal: 0,
        ties: 0,
        mismatches: 0,
        ms: 0.0,
        core: false,
    };
    if let Some(req) = method.violation(view) {
        row.status = format!("skipped: outside domain ({req})");
    } else if let Some(why) = m.too_costly(&s.shot) {
        row.status = format!("skipped: too slow ({why})");
    } else {
        let i = renders.get(m);
        let j = renders.get(reference_method);
        row.ms = renders.done[i].2;
        let (r, reference) = (&renders.done[i].1, &renders.done[j].1);
        let cmp = r.compare(reference, view);
        row.equal = cmp.equal;
        row.ties = cmp.ties();
        row.mismatches = cmp.mismatches;
        let report = &renders.done[i].3;
        row.status = status(
            cmp.mismatches,
            method.exact(),
            report.fell_back(),
            report.clip_failed(),
        )
        .into();
        if let Some(why) = shallow_octree(m, report) {
            row.status = why;
        }
        if let Some(why) = fragment_check(m, view) {
            row.status = why;
        }
        if cmp.mismatches > 0 {
            std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
            let p = out.join(format!("{}-{}-diff.png", s.name, m.name()));
            raster_io::write_png_rgb8(&p, &cmp.diff_image(r))?;
            written.push(p);
        }
    }
    Ok(row)
}

/// The row comparing the local model's shadows by the lights' O-buffers with ray-cast
/// shadows (`--shadows obuffer` against `--shadows raycast`) over the z-buffer's visible set:
/// one sample per pixel and light, equal only bit for bit. None where the scene has no
/// lights; skipped where some material transmits (there the O-buffer tints by `1 - d` and ray
/// casting blocks, by design).
fn shadow_row(s: &NamedShot, renders: &mut Renders<'_, '_>) -> Option<Row> {
    let scene = &s.shot.scene;
    if scene.lights().is_empty() {
        return None;
    }
    let mut row = Row {
        scene: s.name.clone(),
        method: "shadows-obuffer",
        reference: "shadows-raycast",
        status: String::new(),
        equal: 0,
        ties: 0,
        mismatches: 0,
        ms: 0.0,
        core: false,
    };
    if (0..scene.face_count() as u32).any(|f| scene.face_material(f).dissolve < 1.0) {
        row.status = "skipped: outside domain (a transmissive material: obuffer tints)".into();
        return Some(row);
    }
    let view = renders.view;
    let i = renders.get(Method::ZBuffer);
    renders.bar.set_message(format!("{} shadows", s.name));
    let mut visible = renders.done[i].1.clone();
    visible.attach_surface(view);
    let model = shading_local::LocalModel::new(
        scene,
        shading_local::SpectralBasis::new(3).expect("3 samples"),
        shading_local::ModelOptions::default(),
    );
    let ray = shading_local::light_factors(view, &visible, &model, shading_local::Shadows::Raycast);
    let t = Instant::now();
    let ob = shading_local::light_factors(view, &visible, &model, shading_local::Shadows::OBuffer);
    row.ms = t.elapsed().as_secs_f64() * 1e3;
    for (a, b) in ray.factors.iter().zip(&ob.factors) {
        for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
            if x.to_bits() == y.to_bits() {
                row.equal += 1;
            } else {
                row.mismatches += 1;
            }
        }
    }
    row.status = status(row.mismatches, true, false, false).into();
    Some(row)
}

/// Scene `s` cut by its plane towards the eye (`testkit::scenes::section_planes`), capped,
/// as a scene of its own (`NAME-section-eye`); None where it has a boolean operation or the
/// plane leaves nothing.
fn sectioned_eye(s: &NamedShot) -> Option<NamedShot> {
    if s.shot.scene.csg().is_some() {
        return None;
    }
    let (_, plane) = testkit::scenes::section_planes(&s.shot)
        .into_iter()
        .find(|p| p.0 == "eye")?;
    let sec = s
        .shot
        .scene
        .sectioned(&plane, &raster_core::default_cap_material())
        .ok()?;
    Some(NamedShot {
        name: format!("{}-section-eye", s.name),
        shot: raster_core::Shot {
            scene: sec.scene,
            camera: s.shot.camera,
            width: s.shot.width,
            height: s.shot.height,
        },
    })
}

/// The method name of the section rows.
const SECTION: &str = "obuffer-section";

/// The section of scene `s` by `plane`: the O-buffer's per-pixel section
/// ([`visibility_image::OBufferSection`]) against the z-buffer and ray casting on the
/// geometrically sectioned scene ([`raster_core::Scene::sectioned`]), a row each (scene
/// `NAME-section-PLANE`); none where the plane leaves nothing. Mismatches fail the row and
/// write its diff image.
fn section_rows(
    s: &NamedShot,
    plane_name: &str,
    plane: &raster_core::SectionPlane,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<Row>> {
    let name = format!("{}-section-{plane_name}", s.name);
    let sec = match s
        .shot
        .scene
        .sectioned(plane, &raster_core::default_cap_material())
    {
        Ok(sec) => sec,
        // The plane leaves nothing: no row.
        Err(raster_core::SectionError::Scene(_)) => return Ok(Vec::new()),
        // What the construction refuses (a cap with a hole) is a skipped row, said.
        Err(e) => {
            return Ok(vec![Row {
                scene: name,
                method: SECTION,
                reference: Method::ZBuffer.name(),
                status: format!("skipped: {e}"),
                equal: 0,
                ties: 0,
                mismatches: 0,
                ms: 0.0,
                core: false,
            }]);
        }
    };
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    let cut = raster_core::Shot {
        scene: sec.scene.clone(),
        camera: s.shot.camera,
        width: s.shot.width,
        height: s.shot.height,
    };
    let cut_view = cut.view().with_context(|| format!("scene {name}"))?;
    let t = Instant::now();
    let o = visibility_image::OBufferSection { sectioned: &sec }.render(&view);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    // How far, in pixels, the f32 rounding of the crossing points may move the sectioned
    // scene's cut (at the scene's nearest depth): beyond the tie band the rows are reported,
    // not failed (far from the origin, where f32 positions are coarse).
    let cam = &s.shot.camera;
    let (_, hy) = cam.half_extent(f64::from(view.width()) / f64::from(view.height()));
    let per_px = if cam.is_perspective() {
        let nearest = s
            .shot
            .scene
            .positions()
            .iter()
            .map(|p| -cam.to_view(p.as_dvec3()).z)
            .fold(f64::INFINITY, f64::min)
            .max(cam.near());
        2.0 * hy * nearest / f64::from(view.height())
    } else {
        2.0 * hy / f64::from(view.height())
    };
    let drift_px = sec.report.max_rounding / per_px;
    let exact = drift_px <= 1e-3;
    let mut rows = Vec::new();
    for reference in [Method::ZBuffer, Method::RayCast] {
        let r = reference.instance().render(&cut_view);
        let cmp = o.visible.compare(&r.visible, &cut_view);
        if cmp.mismatches > 0 {
            std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
            let p = out.join(format!("{name}-{SECTION}-{}-diff.png", reference.name()));
            raster_io::write_png_rgb8(&p, &cmp.diff_image(&o.visible))?;
            written.push(p);
        }
        rows.push(Row {
            scene: name.clone(),
            method: SECTION,
            reference: reference.name(),
            status: if exact || cmp.mismatches == 0 {
                status(cmp.mismatches, true, false, false).into()
            } else {
                format!(
                    "{}: the f32 crossing points move the cut up to {drift_px:.2} px",
                    status(cmp.mismatches, false, false, false)
                )
            },
            equal: cmp.equal,
            ties: cmp.ties(),
            mismatches: cmp.mismatches,
            ms,
            core: false,
        });
    }
    Ok(rows)
}

/// The reference name of the rows that compare a CSG method with testkit's closed-form
/// oracle (`testkit::csg_oracle`), which shares no code with either CSG method.
const ORACLE: &str = "csg-oracle";

/// CSG method `m` (which ran on scene `s`) against the closed-form oracle as well, where the
/// scene's operands are convex solids: its row (reference [`ORACLE`]), or None where the
/// oracle refuses the scene (an operand not closed or not convex). A mismatch fails the row
/// and writes its diff image.
fn against_oracle(
    s: &NamedShot,
    m: Method,
    renders: &mut Renders<'_, '_>,
    out: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Option<Row>> {
    let Ok(oracle) = testkit::csg_oracle::visible_set(&s.shot) else {
        return Ok(None);
    };
    let view = renders.view;
    let i = renders.get(m);
    let (r, ms, report) = (&renders.done[i].1, renders.done[i].2, &renders.done[i].3);
    let cmp = r.compare(&oracle, view);
    if cmp.mismatches > 0 {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let p = out.join(format!("{}-{}-oracle-diff.png", s.name, m.name()));
        raster_io::write_png_rgb8(&p, &cmp.diff_image(r))?;
        written.push(p);
    }
    Ok(Some(Row {
        scene: s.name.clone(),
        method: m.name(),
        reference: ORACLE,
        status: status(
            cmp.mismatches,
            true,
            report.fell_back(),
            report.clip_failed(),
        )
        .into(),
        equal: cmp.equal,
        ties: cmp.ties(),
        mismatches: cmp.mismatches,
        ms,
        core: false,
    }))
}

/// The status of a row: a method that fell back to another method fails whatever it
/// matched (its result is not that method's), and so does one whose exact geometric
/// operations failed ([`Report::CLIP_FAILURES`]: its result is wrong where they failed); an
/// exact method fails on any mismatch, an approximate one is reported.
fn status(mismatches: u64, exact: bool, fell_back: bool, clip_failed: bool) -> &'static str {
    if fell_back {
        FELL_BACK
    } else if clip_failed {
        CLIP_FAILED
    } else if mismatches == 0 {
        "ok"
    } else if !exact {
        "approximate (reported, not failed)"
    } else {
        "MISMATCH"
    }
}

/// Why an octree row fails for its shape: fewer than three levels or eight leaves, so that
/// it tested one BSP tree rather than an octree (`Method::instance_for` sizes its leaves).
fn shallow_octree(m: Method, report: &Report) -> Option<String> {
    let (depth, leaves) = (report.get("depth")?, report.get("leaves")?);
    (m == Method::Octree && (depth < 2 || leaves < 8))
        .then(|| format!("{SHALLOW}: depth {depth}, {leaves} leaves"))
}

/// The methods verify leaves out of the dense polygon stacks (`testkit::scenes::dense`: 200
/// big overlapping triangles, at the origin and at 1e6, and 150 parallel quads in an
/// orthographic view), which every other method and every line method runs on: Newell, which
/// passes its split cap on the two stacks of triangles and falls back to a BSP order (a
/// fallback fails a row; a limit of Newell's method on cyclic, interpenetrating input).
const NOT_ON_DENSE: &[Method] = &[Method::Newell];

/// Why a Weiler–Atherton row fails its object-precision check
/// (`visibility_image::weiler_atherton::check_fragments`: fragments pairwise disjoint, their
/// union the covered region, to 1e-9 of the image area), if it does; None for other methods.
fn fragment_check(m: Method, view: &View<'_>) -> Option<String> {
    use visibility_image::weiler_atherton::{WeilerAtherton, check_fragments};
    if m != Method::WeilerAtherton {
        return None;
    }
    let (frags, _) = WeilerAtherton::fragments(view);
    check_fragments(view, &frags)
        .why()
        .map(|why| format!("{FRAGMENTS}: {why}"))
}

/// The status prefix of a Weiler–Atherton row whose fragments fail the object-precision check.
const FRAGMENTS: &str = "FRAGMENT CHECK FAILED";

/// The status of a row whose method reported failed region operations.
const CLIP_FAILED: &str = "CLIP FAILED (region operations failed)";

/// The status prefix of an octree row of fewer than three levels.
const SHALLOW: &str = "SHALLOW octree (not tested as an octree)";

/// The status of a row whose method handed the view to another method.
const FELL_BACK: &str = "FELL BACK to another method";

/// The Markdown table of the surface rows, and of the line rows where there are any.
fn table(rows: &[Row], line_rows: &[LineRow]) -> String {
    let mut table = String::from(
        "| scene | method | reference | equal | ties | mismatches | ms | status |\n|---|---|---|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            table,
            "| {} | {} | {} | {} | {} | {} | {:.1} | {} |",
            r.scene, r.method, r.reference, r.equal, r.ties, r.mismatches, r.ms, r.status
        );
    }
    let lines_table = crate::cmd::lines::table(line_rows);
    if !line_rows.is_empty() {
        table = format!(
            "{table}\n## Hidden lines (every edge, against the z-buffer's visible set; at least {} each)\n\n{lines_table}",
            crate::cmd::lines::THRESHOLD
        );
    }
    table
}

/// Writes `out/report.md` (the notes and the table); its path.
fn write_report(out: &Path, notes: &[String], table: &str) -> Result<PathBuf> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let report = out.join("report.md");
    raster_io::write_atomic(
        &report,
        format!("# cargo xtask verify\n\n{}\n\n{table}", notes.join("\n")).as_bytes(),
    )?;
    Ok(report)
}

/// Prints the counts and the files written; failure on any mismatch of an exact method or
/// any failed line check.
fn summary(results: &Results) -> ExitCode {
    let Results {
        rows,
        line_rows,
        written,
        too_few,
        ..
    } = results;
    let bad: u64 = rows
        .iter()
        .filter(|r| r.status == "MISMATCH")
        .map(|r| r.mismatches)
        .sum();
    let ran = rows
        .iter()
        .filter(|r| !r.status.starts_with("skipped"))
        .count();
    let fell_back = rows.iter().filter(|r| r.status == FELL_BACK).count();
    let shallow = rows
        .iter()
        .filter(|r| r.status.starts_with(SHALLOW))
        .count();
    let clip_failed = rows.iter().filter(|r| r.status == CLIP_FAILED).count();
    let fragments = rows
        .iter()
        .filter(|r| r.status.starts_with(FRAGMENTS))
        .count();
    if clip_failed > 0 {
        out!("{clip_failed} runs with failed region operations (failed)");
    }
    if fragments > 0 {
        out!("{fragments} Weiler-Atherton runs failed the fragment check (failed)");
    }
    if shallow > 0 {
        out!("{shallow} octree runs of fewer than three levels (failed)");
    }
    if fell_back > 0 {
        out!("{fell_back} runs fell back to another method (failed)");
    }
    if !too_few.is_empty() {
        out!(
            "ran on fewer core scenes than they must (failed): {}",
            too_few.join(", ")
        );
    }
    out!(
        "{ran} runs, {} skipped, {bad} mismatched pixels (each against a method of other visibility code: raycast for rasterizers, raycast-brute or the z-buffer for raycast and raytrace, raycast for raycast-brute, each other and the closed-form oracle for the CSG methods)",
        rows.len() - ran
    );
    for w in written {
        out!("wrote {}", w.display());
    }
    let line_ran = line_rows
        .iter()
        .filter(|r| !r.status.starts_with("skipped"))
        .count();
    let line_failed = line_rows.iter().filter(|r| !r.pass).count();
    if !line_rows.is_empty() {
        out!(
            "{line_ran} line checks, {} skipped, {line_failed} failed",
            line_rows.len() - line_ran
        );
    }
    if bad == 0
        && line_failed == 0
        && fell_back == 0
        && shallow == 0
        && clip_failed == 0
        && fragments == 0
        && too_few.is_empty()
    {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

#[cfg(test)]
mod tests {
    use super::{
        CLIP_FAILED, FELL_BACK, FRAGMENTS, Method, ORACLE, Renders, Report, against_oracle,
        shallow_octree, status,
    };
    use crate::scenes::NamedShot;

    /// Each CSG method gets a row against the closed-form oracle on a scene of convex
    /// operands, matching it; a scene the oracle refuses (the Cornell box: no boolean
    /// operation) gets none.
    #[test]
    fn csg_methods_are_compared_with_the_oracle() {
        let out = std::env::temp_dir().join("realism-verify-oracle-test");
        for (name, shot, rows) in [
            ("csg-bore", testkit::scenes::csg_bore(48, 40), true),
            ("cornell-box", testkit::scenes::cornell_box(16, 16), false),
        ] {
            let s = NamedShot {
                name: name.into(),
                shot,
            };
            let view = s.shot.view().unwrap();
            let bar = indicatif::ProgressBar::hidden();
            let mut renders = Renders {
                name: &s.name,
                view: &view,
                bar: &bar,
                done: Vec::new(),
            };
            for m in [Method::OBufferCsg, Method::RayCastCsg] {
                let mut written = Vec::new();
                let row = against_oracle(&s, m, &mut renders, &out, &mut written).unwrap();
                assert_eq!(row.is_some(), rows, "{name} {}", m.name());
                if let Some(r) = row {
                    assert_eq!(
                        (r.reference, r.mismatches, r.status.as_str()),
                        (ORACLE, 0, "ok")
                    );
                    assert!(r.equal > 0 && written.is_empty());
                }
            }
        }
    }

    /// An octree row of fewer than three levels or eight leaves fails; other methods'
    /// counters of the same names do not matter.
    #[test]
    fn a_shallow_octree_fails() {
        let report = |depth, leaves| Report {
            counters: vec![("depth", depth), ("leaves", leaves)],
        };
        assert!(shallow_octree(Method::Octree, &report(1, 8)).is_some());
        assert!(shallow_octree(Method::Octree, &report(4, 7)).is_some());
        assert!(shallow_octree(Method::Octree, &report(2, 8)).is_none());
        assert!(shallow_octree(Method::Bsp, &report(0, 1)).is_none());
    }

    /// A fallback fails the row even where the visible set matches (a BSP order painted
    /// for Schumacker equals ray casting, and is still not Schumacker's method).
    #[test]
    fn a_fallback_fails_even_a_matching_row() {
        assert_eq!(status(0, true, true, false), FELL_BACK);
        assert_eq!(status(0, false, true, false), FELL_BACK);
        assert_eq!(status(0, true, false, false), "ok");
        assert_eq!(status(3, true, false, false), "MISMATCH");
        assert_eq!(
            status(3, false, false, false),
            "approximate (reported, not failed)"
        );
    }

    /// A failed region operation fails the row even where the visible set matches: the
    /// report's `clip_failures` counter above zero is the rule, zero or absent is not.
    #[test]
    fn a_clip_failure_fails_even_a_matching_row() {
        let report = |n| Report {
            counters: vec![("fragments", 4), (Report::CLIP_FAILURES, n)],
        };
        assert!(report(1).clip_failed());
        assert!(!report(0).clip_failed());
        assert!(!Report::default().clip_failed());
        assert_eq!(status(0, true, false, report(1).clip_failed()), CLIP_FAILED);
        assert_eq!(status(0, false, false, true), CLIP_FAILED);
        assert_eq!(status(0, true, false, report(0).clip_failed()), "ok");
    }

    /// The Weiler–Atherton row runs the fragment check; other methods' rows do not.
    #[test]
    fn the_weiler_atherton_row_runs_the_fragment_check() {
        let shot = testkit::scenes::cyclic_overlap(48, 48);
        let view = shot.view().unwrap();
        assert_eq!(super::fragment_check(Method::WeilerAtherton, &view), None);
        assert_eq!(super::fragment_check(Method::ZBuffer, &view), None);
        assert!(FRAGMENTS.contains("FAILED"));
    }
}
