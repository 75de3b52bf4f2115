//! `cargo xtask verify`: every registered method on every scene of the suite, within its
//! domain, compared with its reference ([`Method::verify_reference`]: ray casting, and ray
//! casting itself with brute force or the z-buffer); a table, diff images for mismatches,
//! and a non-zero exit on any mismatch.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use crate::registry::line_method::LineMethod;
use crate::registry::method::Method;
use crate::scenes::{NamedShot, resolve, shared_models, shared_scene_files};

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
}

/// Runs `verify`.
pub fn run(a: &VerifyArgs) -> Result<ExitCode> {
    // `--lines` alone runs the line methods only.
    let methods = if a.methods.is_empty() && !a.lines.is_empty() {
        Vec::new()
    } else {
        Method::chosen(&a.methods)
    };
    let line_methods = crate::cmd::lines::chosen(&a.methods, &a.lines);
    let mut line_rows = Vec::new();
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| crate::scenes::out_dir().join("verify"));
    let mut pending: Vec<Pending> = Vec::new();
    let mut notes = Vec::new();
    if a.scenes.is_empty() {
        // The embedded models at their own scene size, the generated cases at --size.
        for (name, ..) in testkit::embedded::MODELS {
            let shot = testkit::embedded::load(name).expect("embedded").shot;
            pending.push(Pending::Ready(Box::new(NamedShot {
                name: name.replace('_', "-"),
                shot,
            })));
        }
        for c in testkit::scenes::generated(a.size, a.size) {
            pending.push(Pending::Ready(Box::new(NamedShot {
                name: c.name,
                shot: c.shot,
            })));
        }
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
    } else {
        for s in &a.scenes {
            pending.push(Pending::Ready(Box::new(resolve(s)?)));
        }
    }
    for n in &notes {
        out!("{n}");
    }
    let bar = ProgressBar::new((pending.len() * methods.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").expect("template"));
    let mut rows = Vec::new();
    let mut written = Vec::new();
    let (width, height) = a.resolution.unzip();
    for p in pending {
        let s = match p {
            Pending::Ready(s) => *s,
            Pending::File(f) => {
                bar.set_message(format!("loading {}", f.display()));
                NamedShot::load(&f)?
            }
        }
        .sized(width, height);
        let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
        // Scene traits are computed once per scene; keep that out of the methods' times.
        let _ = s.shot.scene.traits();
        // Every render of this scene, kept: a method that is another's reference is
        // rendered once, timed where it is first needed.
        let mut rendered: Vec<(Method, raster_core::VisibleSet, f64)> = Vec::new();
        let render = |m: Method, rendered: &mut Vec<(Method, raster_core::VisibleSet, f64)>| {
            if let Some(i) = rendered.iter().position(|r| r.0 == m) {
                return i;
            }
            bar.set_message(format!("{} {}", s.name, m.name()));
            let t = Instant::now();
            let v = m.instance().render(&view).visible;
            rendered.push((m, v, t.elapsed().as_secs_f64() * 1e3));
            rendered.len() - 1
        };
        for &m in &methods {
            bar.set_message(format!("{} {}", s.name, m.name()));
            let method = m.instance();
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
            };
            if let Some(req) = method.violation(&view) {
                row.status = format!("skipped: outside domain ({req})");
            } else if let Some(why) = m.too_costly(&s.shot) {
                row.status = format!("skipped: too slow ({why})");
            } else {
                let i = render(m, &mut rendered);
                let j = render(reference_method, &mut rendered);
                row.ms = rendered[i].2;
                let (r, reference) = (&rendered[i].1, &rendered[j].1);
                let cmp = r.compare(reference, &view);
                row.equal = cmp.equal;
                row.ties = cmp.ties();
                row.mismatches = cmp.mismatches;
                row.status = if cmp.mismatches == 0 {
                    "ok".into()
                } else if !method.exact() {
                    "approximate (reported, not failed)".into()
                } else {
                    "MISMATCH".into()
                };
                if cmp.mismatches > 0 {
                    std::fs::create_dir_all(&out)
                        .with_context(|| format!("creating {}", out.display()))?;
                    let p = out.join(format!("{}-{}-diff.png", s.name, m.name()));
                    raster_io::write_png_rgb8(&p, &cmp.diff_image(r))?;
                    written.push(p);
                }
            }
            rows.push(row);
            bar.inc(1);
        }
        if !line_methods.is_empty() {
            bar.set_message(format!("{} lines", s.name));
            let z = render(Method::ZBuffer, &mut rendered);
            line_rows.extend(crate::cmd::lines::check(
                &s.name,
                &view,
                &line_methods,
                &rendered[z].1,
            ));
        }
    }
    bar.finish_and_clear();
    let mut table = String::from(
        "| scene | method | reference | equal | ties | mismatches | ms | status |\n|---|---|---|---:|---:|---:|---:|---|\n",
    );
    for r in &rows {
        let _ = writeln!(
            table,
            "| {} | {} | {} | {} | {} | {} | {:.1} | {} |",
            r.scene, r.method, r.reference, r.equal, r.ties, r.mismatches, r.ms, r.status
        );
    }
    let lines_table = crate::cmd::lines::table(&line_rows);
    if !line_rows.is_empty() {
        table = format!(
            "{table}\n## Hidden lines (every edge, against the z-buffer's visible set; at least {} each)\n\n{lines_table}",
            crate::cmd::lines::THRESHOLD
        );
    }
    out_raw!("{table}");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let report = out.join("report.md");
    raster_io::write_atomic(
        &report,
        format!("# cargo xtask verify\n\n{}\n\n{table}", notes.join("\n")).as_bytes(),
    )?;
    written.push(report);
    let bad: u64 = rows
        .iter()
        .filter(|r| r.status == "MISMATCH")
        .map(|r| r.mismatches)
        .sum();
    let ran = rows
        .iter()
        .filter(|r| !r.status.starts_with("skipped"))
        .count();
    out!(
        "{ran} runs, {} skipped, {bad} mismatched pixels (reference: raycast; raycast against raycast-brute, or zbuffer where brute force is too slow)",
        rows.len() - ran
    );
    for w in &written {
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
    Ok(if bad == 0 && line_failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
