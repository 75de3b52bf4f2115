//! `cargo xtask render`: one scene, one method, a PNG (and on request the id and depth maps),
//! optionally timed.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};

use crate::methods::Method;
use crate::scenes::resolve;

/// Arguments of `render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file, or an embedded model's name.
    #[arg(default_value = "cornell_box")]
    scene: String,
    /// Hidden-surface method.
    #[arg(long, value_enum, default_value = "zbuffer")]
    method: Method,
    /// Image width (default: the scene's).
    #[arg(long)]
    width: Option<u32>,
    /// Image height (default: the scene's).
    #[arg(long)]
    height: Option<u32>,
    /// Output PNG (default: out/SCENE.png in the workspace).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Also write the id map (RGBA PNG, CONVENTIONS.md).
    #[arg(long)]
    ids: Option<PathBuf>,
    /// Also write the depth map (raw little-endian f32).
    #[arg(long)]
    depth: Option<PathBuf>,
    /// Time the visibility pass: one warm-up, then N runs; prints one JSON line.
    #[arg(long, value_name = "N")]
    time: Option<u32>,
}

/// Runs `render`.
pub fn run(a: &RenderArgs) -> Result<ExitCode> {
    let mut s = resolve(&a.scene)?;
    if let Some(w) = a.width {
        s.shot.width = w;
    }
    if let Some(h) = a.height {
        s.shot.height = h;
    }
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    let method = a.method.instance();
    if let Some(why) = a.method.too_costly(&s.shot) {
        eprintln!(
            "warning: {} on {} means {why}; this will take a while",
            method.name(),
            s.name
        );
    }
    let start = Instant::now();
    let mut rendered = method.render_checked(&view)?;
    let first_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(n) = a.time {
        let n = n.max(1);
        let mut t: Vec<f64> = (0..n)
            .map(|_| {
                let s = Instant::now();
                rendered = method.render(&view);
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        t.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            t[n as usize / 2]
        } else {
            (t[n as usize / 2 - 1] + t[n as usize / 2]) / 2.0
        };
        out!(
            "{{\"scene\":\"{}\",\"method\":\"{}\",\"width\":{},\"height\":{},\"triangles\":{},\"threads\":{},\"runs\":{},\"median_ms\":{:.3},\"min_ms\":{:.3},\"max_ms\":{:.3}}}",
            s.name,
            method.name(),
            view.width(),
            view.height(),
            s.shot.scene.triangles().len(),
            rayon::current_num_threads(),
            n,
            median,
            t[0],
            t[n as usize - 1]
        );
    }
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| crate::out_dir().join(format!("{}.png", s.name)));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let img = shading_local::flat(&view, &rendered.visible);
    raster_io::write_png_linear(&out, &img)?;
    out!(
        "rendered {} with {} at {}x{} in {:.1} ms (first run): {}",
        s.name,
        method.name(),
        view.width(),
        view.height(),
        first_ms,
        rendered.report
    );
    out!("wrote {}", out.display());
    if let Some(p) = &a.ids {
        raster_io::write_ids_png(p, rendered.visible.ids())?;
        out!("wrote {} (id map)", p.display());
    }
    if let Some(p) = &a.depth {
        raster_io::write_depth(p, rendered.visible.depth())?;
        out!("wrote {} (depth, f32 little-endian)", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
