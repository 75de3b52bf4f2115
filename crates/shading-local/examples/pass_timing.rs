//! Times the shading pass against the z-buffer pass it shades, in one run: the z-buffer
//! render, then Gouraud and Phong shading with incremental (`screen`) and closed-form
//! (`screen-closed`) interpolation, alternating round by round so that a busy machine
//! slows them alike; prints each one's median in milliseconds. Threads: `RAYON_NUM_THREADS`.
//!
//! `cargo run --release -p shading-local --example pass_timing -- [SCENE] [WIDTH HEIGHT [ROUNDS]]`
//! with SCENE a scene file or an embedded model's name (default: the Cornell box), the
//! size 1920x1080 and 25 rounds by default.

use std::hint::black_box;
use std::time::Instant;

use raster_core::HiddenSurface;
use shading_local::{Interpolation, ShadeOptions, Shader, Shading};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().map_or("cornell_box", String::as_str);
    let number = |i: usize, default: u32| -> Result<u32, Box<dyn std::error::Error>> {
        Ok(args
            .get(i)
            .map(|s| s.parse())
            .transpose()?
            .unwrap_or(default))
    };
    let (width, height, rounds) = (number(1, 1920)?, number(2, 1080)?, number(3, 25)?.max(1));
    let mut shot = match testkit::scenes::embedded(scene, width, height) {
        Some(s) => s,
        None => raster_io::load_scene(std::path::Path::new(scene))?.shot,
    };
    (shot.width, shot.height) = (width, height);
    let view = shot.view()?;
    let zbuffer = visibility_image::ZBuffer::default();
    let vis = zbuffer.render(&view).visible;
    let mut passes = Vec::new();
    for (shading, interpolation, name) in [
        (Shading::Gouraud, Interpolation::Screen, "gouraud screen"),
        (
            Shading::Gouraud,
            Interpolation::ScreenClosed,
            "gouraud screen-closed",
        ),
        (Shading::Phong, Interpolation::Screen, "phong screen"),
        (
            Shading::Phong,
            Interpolation::ScreenClosed,
            "phong screen-closed",
        ),
    ] {
        let options = ShadeOptions {
            shading,
            interpolation,
            ..ShadeOptions::default()
        };
        passes.push((name, Shader::new(&shot.scene, options)?, Vec::new()));
    }
    let mut z = Vec::new();
    for _ in 0..rounds {
        let t = Instant::now();
        black_box(zbuffer.render(&view));
        z.push(t.elapsed().as_secs_f64() * 1e3);
        for (_, shader, times) in &mut passes {
            let t = Instant::now();
            black_box(shader.shade(&view, &vis));
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "{scene} {width}x{height}, {} threads, medians of {rounds} alternating rounds:",
        rayon::current_num_threads()
    );
    println!("  zbuffer: {:.2} ms", median(&mut z));
    for (name, _, times) in &mut passes {
        println!("  {name}: {:.2} ms", median(times));
    }
    Ok(())
}
