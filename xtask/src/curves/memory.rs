//! `cargo xtask bench memory`: the peak memory (max RSS) of the whole `render` command on
//! the bunny, the z-buffer against the scanline z-buffer (bands of 32 rows, and of 1 row:
//! the one-scanline buffer), at 4096x4096 and 8192x8192 (`--quick`: 2048 and 4096). Each
//! render runs as a child of a `peak-rss` child of this runner, which reads the render's
//! peak with `getrusage(RUSAGE_CHILDREN)` (Linux only; elsewhere the command fails with a
//! message). The scanline z-buffer's render streams bands to the PNG, so its peak is the
//! scene, the binned triangles and a few bands, where the z-buffer's holds the whole visible
//! set and image. Without ../shared/models the embedded spot stands in, and the table says so.

use std::fmt::Write as _;

use anyhow::{Context, Result};

use crate::curves::vocab::{Ctx, Curve, Point};

/// One measured render: its peak resident set (KB) and wall time (ms).
fn peak(args: &[String]) -> Result<(u64, f64)> {
    let exe = std::env::current_exe().context("finding this runner")?;
    let out = std::process::Command::new(exe)
        .arg("--threads")
        .arg(rayon::current_num_threads().to_string())
        .arg("peak-rss")
        .arg("--")
        .args(args)
        .output()
        .context("running peak-rss")?;
    let text = String::from_utf8_lossy(&out.stdout);
    anyhow::ensure!(
        out.status.success(),
        "peak-rss {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.starts_with("peak_rss_kb "))
        .with_context(|| format!("no peak in {text:?}"))?;
    let f: Vec<&str> = line.split_whitespace().collect();
    let kb = f
        .get(1)
        .and_then(|v| v.parse().ok())
        .context("peak_rss_kb")?;
    let ms = f.get(3).and_then(|v| v.parse().ok()).context("wall_ms")?;
    Ok((kb, ms))
}

/// The table and the chart (peak MB against pixels; a point's `error` is its peak over the
/// z-buffer's at the same size).
pub fn measure(ctx: &Ctx) -> Result<(String, Vec<Curve>)> {
    let (scene, name) = match crate::scenes::shared_models() {
        Some(d) if d.join("bunny.toml").is_file() => {
            (d.join("bunny.toml").display().to_string(), "bunny")
        }
        _ => ("spot".to_owned(), "spot (../shared/models absent)"),
    };
    let sizes: &[u32] = if ctx.quick {
        &[2048, 4096]
    } else {
        &[4096, 8192]
    };
    let dir = std::env::temp_dir().join(format!("xtask-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let variants: [(&str, &[&str]); 3] = [
        ("zbuffer", &["--method", "zbuffer"]),
        ("scanline-zbuffer", &["--method", "scanline-zbuffer"]),
        (
            "scanline-zbuffer --band 1",
            &["--method", "scanline-zbuffer", "--band", "1"],
        ),
    ];
    let mut md = format!(
        "\n## Peak memory of the whole render command ({name}, flat shading, PNG)\n\n\
         Max RSS of `render SCENE --method M --width N --height N -o out.png` (getrusage of \
         the child; {} threads). Target: scanline-zbuffer at most 0.6x the z-buffer's at \
         4096x4096.\n\n| method | size | peak MB | bytes per pixel | x zbuffer | wall ms |\n\
         |---|---|---:|---:|---:|---:|\n",
        rayon::current_num_threads()
    );
    let mut points = Vec::new();
    let result = (|| -> Result<()> {
        for &n in sizes {
            let png = dir.join(format!("m{n}.png"));
            let mut z_kb = None;
            for (label, extra) in variants {
                let mut args: Vec<String> = ["render", &scene, "--width"]
                    .iter()
                    .map(|s| (*s).to_owned())
                    .collect();
                args.extend([n.to_string(), "--height".into(), n.to_string(), "-o".into()]);
                args.push(png.display().to_string());
                args.extend(extra.iter().map(|s| (*s).to_owned()));
                let (kb, ms) = peak(&args)?;
                let z = *z_kb.get_or_insert(kb);
                let ratio = kb as f64 / z as f64;
                let mb = kb as f64 / 1024.0;
                let px = f64::from(n) * f64::from(n);
                let _ = writeln!(
                    md,
                    "| {label} | {n}x{n} | {mb:.0} | {:.1} | {ratio:.3} | {ms:.0} |",
                    kb as f64 * 1024.0 / px
                );
                out!("memory: {label} at {n}x{n}: {mb:.0} MB ({ratio:.3}x zbuffer)");
                points.push(Point {
                    variant: label.to_owned(),
                    setting: format!("{n}x{n}"),
                    x: px / 1e6,
                    y: mb,
                    time_ms: ms,
                    error: ratio,
                });
            }
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    let curve = Curve {
        id: "memory".into(),
        title: format!("Peak memory of render, z-buffer and scanline z-buffer ({name})"),
        reference: "the z-buffer's render at the same size (error: peak over its peak)",
        x_label: "megapixels",
        y_label: "peak MB",
        x_log: false,
        points,
    };
    Ok((md, vec![curve]))
}
