//! `cargo xtask bench speed`: the z-buffer and ray casting beside the independent peers of
//! ../shared/peers (llvmpipe's plain z-buffer pass, Embree's robust primary rays), measured
//! in the same run: a table of medians for the bunny and the dragon at 512x512 and
//! 1920x1080 with 1 and 2 threads, the time to a first image (load, view, BVH build, first
//! pass) beside Embree's commit, and scaling charts of time against triangle count and pixel
//! count. Without the peers' Python environment (`.venv-peers`) or ../shared/models the
//! peers' columns are left out with a message.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use raster_core::{HiddenSurface, Shot};
use visibility_image::{RayCast, ZBuffer};

use crate::curves::vocab::{Ctx, Curve, Point, time_median};

/// What one run of the peers' `ref_ids.py --json` printed: its numeric fields.
type PeerRun = BTreeMap<String, f64>;

/// The peers' interpreter and script, when set up.
fn peers() -> Option<(PathBuf, PathBuf)> {
    let root = crate::scenes::root();
    let py = root.join(".venv-peers/bin/python");
    let script = root.join("../shared/peers/ref_ids.py");
    (py.exists() && script.exists()).then_some((py, script))
}

/// The numeric `"key": value` pairs of a one-line JSON object.
fn numbers(line: &str) -> PeerRun {
    let mut m = PeerRun::new();
    for part in line.trim_matches(|c| c == '{' || c == '}').split(", \"") {
        let Some((k, v)) = part.split_once("\": ") else {
            continue;
        };
        if let Ok(x) = v.trim().parse::<f64>() {
            m.insert(k.trim_matches('"').to_owned(), x);
        }
    }
    m
}

/// Runs a peer (`gl` in plain mode or `embree`) on `scene` at `w` x `h` with `threads`
/// threads, timing `frames` frames; None when it cannot run.
fn peer(
    scene: &Path,
    backend: &str,
    w: u32,
    h: u32,
    threads: usize,
    frames: usize,
) -> Option<PeerRun> {
    let (py, script) = peers()?;
    let out = std::process::Command::new(py)
        .arg(script)
        .arg(scene)
        .args([
            "--backend",
            backend,
            "--width",
            &w.to_string(),
            "--height",
            &h.to_string(),
        ])
        .args([
            "--time",
            &frames.to_string(),
            "--threads",
            &threads.to_string(),
        ])
        .args(["--json", "/dev/stdout"])
        .env("LP_NUM_THREADS", threads.to_string())
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.starts_with('{'))?;
    Some(numbers(line))
}

/// llvmpipe's median frame (ms) and Embree's median trace (ms), each where it ran.
fn peer_ms(
    scene: &Path,
    w: u32,
    h: u32,
    threads: usize,
    frames: usize,
) -> (Option<f64>, Option<PeerRun>) {
    let gl = peer(scene, "gl", w, h, threads, frames)
        .and_then(|r| r.get("frame_s_median").map(|s| s * 1e3));
    let embree = peer(scene, "embree", w, h, threads, frames);
    (gl, embree)
}

fn load(dir: &Path, name: &str, w: u32, h: u32) -> Result<(Shot, PathBuf)> {
    let p = dir.join(format!("{name}.toml"));
    let shot = crate::scenes::load_shot(&p, w, h)?;
    Ok((shot, p))
}

/// Our medians (ms) for the z-buffer and ray casting with `threads` threads (the BVH built
/// before timing).
fn ours(shot: &Shot, threads: usize, repeats: usize) -> Result<(f64, f64)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| {
        let view = shot.view()?;
        let _ = view.bvh();
        let (z, _) = time_median(repeats, || ZBuffer::default().render(&view));
        let (r, _) = time_median(repeats, || RayCast.render(&view));
        Ok((z, r))
    })
}

fn ratio(a: Option<f64>, b: f64) -> String {
    a.map_or_else(|| "–".into(), |a| format!("{:.2}×", a / b))
}

fn ms(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.1}"))
}

/// The speed table, the time to a first image and the scaling charts.
pub fn measure(ctx: &Ctx) -> Result<(String, Vec<Curve>)> {
    let mut md = String::new();
    let Some(dir) = crate::scenes::shared_models() else {
        let _ = writeln!(
            md,
            "\n## Speed against the peers\n\nSkipped: ../shared/models is missing."
        );
        out!("speed: ../shared/models is missing; skipped");
        return Ok((md, Vec::new()));
    };
    let have_peers = peers().is_some();
    if !have_peers {
        out!(
            "speed: the peers' Python environment (.venv-peers, ../shared/peers) is missing; their columns are left out"
        );
    }
    let frames = if ctx.quick { 5 } else { 10 };
    let scenes: &[&str] = if ctx.quick {
        &["bunny"]
    } else {
        &["bunny", "dragon"]
    };
    let sizes: &[(u32, u32)] = &[(512, 512), (1920, 1080)];
    let threads: &[usize] = if ctx.quick { &[2] } else { &[1, 2] };
    let _ = writeln!(
        md,
        "\n## Speed against the peers\n\nMedians in ms, measured in this run{}: our z-buffer beside llvmpipe's plain z-buffer pass (`ref_ids.py --backend gl --time`), our ray casting beside Embree's robust primary rays (`--backend embree --time`); the BVH is built before timing (its build is in the next table). Ratios above 1 mean ours is faster.\n\n| scene | triangles | size | threads | zbuffer | llvmpipe | zbuffer speed-up | raycast | Embree | raycast speed-up |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|",
        if have_peers {
            ""
        } else {
            " (peers not set up: their columns are empty)"
        }
    );
    for name in scenes {
        for &(w, h) in sizes {
            let (shot, path) = load(&dir, name, w, h)?;
            for &t in threads {
                let (z, r) = ours(&shot, t, ctx.repeats)?;
                let (gl, em) = peer_ms(&path, w, h, t, frames);
                let em = em.and_then(|e| e.get("trace_s_median").map(|s| s * 1e3));
                let _ = writeln!(
                    md,
                    "| {name} | {} | {w}x{h} | {t} | {z:.1} | {} | {} | {r:.1} | {} | {} |",
                    shot.scene.triangles().len(),
                    ms(gl),
                    ratio(gl, z),
                    ms(em),
                    ratio(em, r)
                );
                out!(
                    "speed: {name} {w}x{h} {t} threads: zbuffer {z:.1} ms (llvmpipe {}), raycast {r:.1} ms (Embree {})",
                    ms(gl),
                    ms(em)
                );
            }
        }
    }
    first_image(&dir, ctx, &mut md)?;
    let curves = vec![
        triangle_scaling(&dir, ctx, frames)?,
        pixel_scaling(&dir, ctx, frames)?,
    ];
    Ok((md, curves))
}

/// Time to a first image of the dragon (the bunny with `--quick`) at 1920x1080, 2 threads.
fn first_image(dir: &Path, ctx: &Ctx, md: &mut String) -> Result<()> {
    let name = if ctx.quick { "bunny" } else { "dragon" };
    let path = dir.join(format!("{name}.toml"));
    let (w, h) = (1920, 1080);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let rows: Vec<(&str, f64)> = pool.install(|| -> Result<Vec<(&str, f64)>> {
        let t = Instant::now();
        let shot = crate::scenes::load_shot(&path, w, h)?;
        let load_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let view = shot.view()?;
        let view_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let _ = shot.scene.traits();
        let traits_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let _ = ZBuffer::default().render(&view);
        let z_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let bvh = view.bvh();
        let bvh_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let _ = bvh.primary_bounds(view.camera().is_perspective());
        let bounds_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let _ = RayCast.render(&view);
        let r_ms = t.elapsed().as_secs_f64() * 1e3;
        Ok(vec![
            ("load (OBJ parse, weld, triangulate)", load_ms),
            ("view (positions to view space)", view_ms),
            (
                "scene traits (closed, oriented: the back-face decision)",
                traits_ms,
            ),
            ("first z-buffer pass", z_ms),
            ("BVH build (obvhs PLOC, fast preset, parallel)", bvh_ms),
            ("projected rectangles of the triangles", bounds_ms),
            ("first ray-casting pass", r_ms),
        ])
    })?;
    let embree = peer(&path, "embree", w, h, 2, 3);
    let _ = writeln!(
        md,
        "\n### Time to a first image: {name} at {w}x{h}, 2 threads\n\n| step | ours ms | Embree ms |\n|---|---:|---:|"
    );
    let e = |k: &str| embree.as_ref().and_then(|e| e.get(k).map(|s| s * 1e3));
    for (step, t) in &rows {
        let theirs = match *step {
            s if s.starts_with("load") => e("load_s"),
            s if s.starts_with("BVH") => e("bvh_build_s_median"),
            s if s.starts_with("view") => e("geometry_copy_s_median"),
            _ => None,
        };
        let _ = writeln!(md, "| {step} | {t:.1} | {} |", ms(theirs));
    }
    let ours_bvh = rows
        .iter()
        .find(|r| r.0.starts_with("BVH"))
        .map_or(0.0, |r| r.1);
    if let Some(c) = e("bvh_build_s_median") {
        let _ = writeln!(
            md,
            "\nBVH build against Embree's commit (`bvh_build_s_median`): {:.2}× its time (target 1.5×). Embree's geometry copy (its row beside \"view\") is the Python-side buffer set-up of ref_ids.py.",
            ours_bvh / c
        );
    }
    out!(
        "speed: first image of {name}: {}",
        rows.iter()
            .map(|(s, t)| format!("{} {t:.0} ms", s.split(' ').next().unwrap_or(s)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

fn push(points: &mut Vec<Point>, variant: &str, setting: String, x: f64, y: Option<f64>) {
    if let Some(y) = y {
        points.push(Point {
            variant: variant.into(),
            setting,
            x,
            y,
            time_ms: y,
            error: 0.0,
        });
    }
}

/// Time against triangle count at 512x512, 2 threads: the bunny's resolutions, the bunny,
/// the dragon.
fn triangle_scaling(dir: &Path, ctx: &Ctx, frames: usize) -> Result<Curve> {
    let names: &[&str] = if ctx.quick {
        &["bunny_res4", "bunny"]
    } else {
        &["bunny_res4", "bunny_res3", "bunny_res2", "bunny", "dragon"]
    };
    let mut points = Vec::new();
    for name in names {
        let (shot, path) = load(dir, name, 512, 512)?;
        let n = shot.scene.triangles().len() as f64;
        let (z, r) = ours(&shot, 2, ctx.repeats)?;
        let (gl, em) = peer_ms(&path, 512, 512, 2, frames);
        let em = em.and_then(|e| e.get("trace_s_median").map(|s| s * 1e3));
        push(&mut points, "zbuffer", (*name).into(), n, Some(z));
        push(&mut points, "llvmpipe", (*name).into(), n, gl);
        push(&mut points, "raycast", (*name).into(), n, Some(r));
        push(&mut points, "Embree", (*name).into(), n, em);
    }
    Ok(Curve {
        id: "speed_triangles".into(),
        title: "Time against triangle count, 512x512, 2 threads (peers in the same run)".into(),
        reference: "none (time only); llvmpipe plain pass and Embree primary rays through ../shared/peers",
        x_label: "triangles",
        y_label: "median ms",
        x_log: true,
        points,
    })
}

/// Time against pixel count for the bunny, 2 threads.
fn pixel_scaling(dir: &Path, ctx: &Ctx, frames: usize) -> Result<Curve> {
    let sizes: &[(u32, u32)] = if ctx.quick {
        &[(256, 256), (1920, 1080)]
    } else {
        &[
            (256, 256),
            (512, 512),
            (1024, 768),
            (1920, 1080),
            (2560, 1440),
        ]
    };
    let mut points = Vec::new();
    for &(w, h) in sizes {
        let (shot, path) = load(dir, "bunny", w, h)?;
        let px = f64::from(w * h);
        let (z, r) = ours(&shot, 2, ctx.repeats)?;
        let (gl, em) = peer_ms(&path, w, h, 2, frames);
        let em = em.and_then(|e| e.get("trace_s_median").map(|s| s * 1e3));
        let s = format!("{w}x{h}");
        push(&mut points, "zbuffer", s.clone(), px, Some(z));
        push(&mut points, "llvmpipe", s.clone(), px, gl);
        push(&mut points, "raycast", s.clone(), px, Some(r));
        push(&mut points, "Embree", s, px, em);
    }
    Ok(Curve {
        id: "speed_pixels".into(),
        title: "Time against pixel count, bunny, 2 threads (peers in the same run)".into(),
        reference: "none (time only); llvmpipe plain pass and Embree primary rays through ../shared/peers",
        x_label: "pixels",
        y_label: "median ms",
        x_log: true,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peer_json_numbers_are_read() {
        let m = numbers(
            r#"{"backend": "embree", "triangles": 871414, "bvh_build_s_median": 0.18, "loadavg_1m": [1.0, 1.1], "trace_s_median": 0.0236}"#,
        );
        assert_eq!(m.get("triangles"), Some(&871414.0));
        assert_eq!(m.get("bvh_build_s_median"), Some(&0.18));
        assert_eq!(m.get("trace_s_median"), Some(&0.0236));
        assert!(!m.contains_key("backend"));
    }
}
