//! The line check shared by `verify` and `stress`: each registered hidden-line
//! method, inside its domain, drawing every edge, checked against a visible set of the same
//! view ([`raster_core::check_lines`]: soundness, hidden soundness, completeness, each at
//! least [`THRESHOLD`], and no wrong stretch longer than [`LineCheck::RUN_LIMIT_PX`]) at the
//! resolution where the median face is [`raster_core::MIN_FACE_PX`] across
//! ([`raster_core::line_check_size`]), and Roberts against Appel where both apply (visible
//! lengths within [`AGREEMENT`] of the total).

use std::fmt::Write as _;
use std::time::Instant;

use raster_core::{EdgeSelection, LineCheck, View, VisibleSet};

use crate::registry::line_method::LineMethod;
use crate::registry::method::Method;

/// The least soundness, hidden soundness and completeness a line method must reach.
pub const THRESHOLD: f64 = LineCheck::THRESHOLD;

/// The largest difference of visible length between two line methods, relative to the
/// total length of the drawing.
pub const AGREEMENT: f64 = 1e-6;

/// The line methods a run checks: those named, or every one when no surface method is
/// named either.
pub fn chosen<M>(methods: &[M], lines: &[LineMethod]) -> Vec<LineMethod> {
    if !lines.is_empty() {
        lines.to_vec()
    } else if methods.is_empty() {
        LineMethod::ALL.to_vec()
    } else {
        Vec::new()
    }
}

/// The surface and line methods a run of `verify` or `stress` checks: `--lines` alone runs
/// the line methods only; otherwise the surface methods named (or all) and the line
/// methods of [`chosen`].
pub fn chosen_methods(methods: &[Method], lines: &[LineMethod]) -> (Vec<Method>, Vec<LineMethod>) {
    let surface = if methods.is_empty() && !lines.is_empty() {
        Vec::new()
    } else {
        Method::chosen(methods)
    };
    (surface, chosen(methods, lines))
}

/// One line method on one view.
#[derive(Debug, Clone)]
pub struct LineRow {
    /// Scene or case.
    pub scene: String,
    /// Method name, or `roberts = appel` for the agreement row.
    pub method: String,
    /// The image size the check ran at ([`raster_core::line_check_size`]).
    pub size: (u32, u32),
    /// The check against the visible set, where the method ran.
    pub check: Option<LineCheck>,
    /// Visible length (px).
    pub visible_px: f64,
    /// Hidden length (px).
    pub hidden_px: f64,
    /// Wall time of the render, ms.
    pub ms: f64,
    /// ok, skipped ..., FAIL ...
    pub status: String,
    /// False where it failed.
    pub pass: bool,
}

impl LineRow {
    /// A row of `method` on `scene` at `size` that has not run yet (passing, no status).
    fn new(scene: &str, method: &str, size: (u32, u32)) -> LineRow {
        LineRow {
            scene: scene.to_owned(),
            method: method.to_owned(),
            size,
            check: None,
            visible_px: 0.0,
            hidden_px: 0.0,
            ms: 0.0,
            status: String::new(),
            pass: true,
        }
    }
}

/// Runs `methods` on `view` at the check's resolution ([`raster_core::line_check_size`]:
/// `view`'s camera, the image enlarged until the median face is
/// [`raster_core::MIN_FACE_PX`] across), drawing every edge, and checks each against the
/// visible set `visible_of` gives for that view; adds the Roberts-against-Appel row where
/// both ran. Panics of a method are caught and failed.
pub fn check(
    scene: &str,
    view: &View<'_>,
    methods: &[LineMethod],
    visible_of: &dyn Fn(&View<'_>) -> VisibleSet,
) -> Vec<LineRow> {
    let mut rows = Vec::new();
    let size = raster_core::line_check_size(view);
    let big;
    let view = if size == (view.width(), view.height()) {
        view
    } else {
        match View::new(view.scene(), view.camera(), size.0, size.1) {
            Ok(v) => {
                big = v;
                &big
            }
            Err(e) => {
                return methods
                    .iter()
                    .map(|m| LineRow {
                        status: format!("FAIL: no view at the check's size: {e}"),
                        pass: false,
                        ..LineRow::new(scene, m.name(), size)
                    })
                    .collect();
            }
        }
    };
    let mut visible: Option<VisibleSet> = None;
    let mut lengths: Vec<(LineMethod, f64, f64)> = Vec::new();
    for &m in methods {
        let method = m.instance(EdgeSelection::All);
        let mut row = LineRow::new(scene, m.name(), size);
        if let Some(req) = method.domain().violation_in(view) {
            row.status = format!("skipped: outside domain ({req})");
            rows.push(row);
            continue;
        }
        let t = Instant::now();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| method.render(view)));
        row.ms = t.elapsed().as_secs_f64() * 1e3;
        let Ok(r) = r else {
            row.pass = false;
            row.status = "FAIL: panicked".into();
            rows.push(row);
            continue;
        };
        let visible = visible.get_or_insert_with(|| visible_of(view));
        let c = raster_core::check_lines(view, &r.lines, visible);
        row.visible_px = r.lines.length(true);
        row.hidden_px = r.lines.length(false);
        lengths.push((m, row.visible_px, row.visible_px + row.hidden_px));
        let mut wrong = c.failures();
        if let Some(q) = qi_failure(&r.report) {
            wrong.insert(0, q);
        }
        row.check = Some(c);
        row.pass = wrong.is_empty();
        row.status = if row.pass {
            "ok".into()
        } else {
            format!("FAIL: {}", wrong.join(", "))
        };
        rows.push(row);
    }
    let get = |m: LineMethod| lengths.iter().find(|l| l.0 == m);
    if let (Some(r), Some(a)) = (get(LineMethod::Roberts), get(LineMethod::Appel)) {
        let diff = (r.1 - a.1).abs() / a.2.max(f64::MIN_POSITIVE);
        let pass = diff <= AGREEMENT;
        rows.push(LineRow {
            scene: scene.to_owned(),
            method: "roberts = appel".into(),
            size,
            check: None,
            visible_px: r.1 - a.1,
            hidden_px: 0.0,
            ms: 0.0,
            status: if pass {
                format!("ok (visible lengths differ by {diff:.1e} of the total)")
            } else {
                format!("FAIL: visible lengths differ by {diff:.1e} of the total")
            },
            pass,
        });
    }
    rows
}

/// Why a line drawing fails whatever its check says: Appel's quantitative invisibility came
/// out inconsistent somewhere (the same point reached with two QI values, counted as
/// `qi_inconsistencies`, which must be zero on every scene it runs on).
fn qi_failure(report: &raster_core::Report) -> Option<String> {
    let n = report.get("qi_inconsistencies")?;
    (n > 0).then(|| format!("{n} QI inconsistencies"))
}

/// The Markdown table of `rows`.
pub fn table(rows: &[LineRow]) -> String {
    let mut t = String::from(
        "| scene | method | size | soundness | hidden | completeness | longest wrong px | visible px | hidden px | ms | status |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let f = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.5}"));
        let run = r.check.map_or(String::new(), |c| {
            format!(
                "{:.1}",
                c.longest_unsound_px
                    .max(c.longest_unhidden_px)
                    .max(c.longest_uncovered_px as f64)
            )
        });
        let _ = writeln!(
            t,
            "| {} | {} | {}x{} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {} |",
            r.scene,
            r.method,
            r.size.0,
            r.size.1,
            f(r.check.map(|c| c.soundness())),
            f(r.check.map(|c| c.hidden_soundness())),
            f(r.check.map(|c| c.completeness())),
            run,
            r.visible_px,
            r.hidden_px,
            r.ms,
            r.status
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A drawing with any QI inconsistency fails; a method without the counter, or with
    /// zero, does not.
    #[test]
    fn qi_inconsistencies_fail_a_line_row() {
        let with = |n| raster_core::Report {
            counters: vec![("qi_inconsistencies", n)],
        };
        assert!(qi_failure(&with(1)).is_some());
        assert!(qi_failure(&with(0)).is_none());
        assert!(qi_failure(&raster_core::Report::default()).is_none());
    }

    #[test]
    fn both_methods_pass_and_agree_on_the_platonic_solids() {
        let shot = testkit::scenes::embedded("platonic_solids", 128, 128).expect("embedded");
        let view = shot.view().unwrap();
        let z = |v: &View<'_>| Method::ZBuffer.instance().render(v).visible;
        let rows = check("platonic", &view, &LineMethod::ALL, &z);
        assert_eq!(rows.len(), 3, "{}", table(&rows));
        assert!(rows.iter().all(|r| r.pass), "{}", table(&rows));
        assert!(rows[0].visible_px > 100.0);
    }

    #[test]
    fn a_wrong_visible_set_fails_the_check() {
        // The drawing of one view checked against the id map of another.
        let a = testkit::scenes::embedded("platonic_solids", 96, 96).expect("embedded");
        let mut b = a.clone();
        b.camera = raster_core::Camera::new(
            a.camera.eye() * 1.3,
            a.camera.target(),
            a.camera.up(),
            a.camera.projection(),
            a.camera.near(),
            a.camera.far(),
        )
        .unwrap();
        let moved = |v: &View<'_>| {
            let w = View::new(&b.scene, &b.camera, v.width(), v.height()).unwrap();
            Method::ZBuffer.instance().render(&w).visible
        };
        let rows = check("moved", &a.view().unwrap(), &[LineMethod::Appel], &moved);
        assert!(!rows[0].pass, "{}", table(&rows));
    }
}
