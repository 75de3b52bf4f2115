//! Trace the mirror-and-glass Cornell box (Whitted: reflection, refraction, shadow rays) and
//! write it as PNG (clamped sRGB) or OpenEXR (linear), by the output's extension.
//!
//! `cargo run --release -p raytrace --example glass_box -- [OUT.png|OUT.exr] [SIZE]`

use std::path::Path;

use raytrace::{TraceOptions, Tracer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().map_or("glass_box.png", String::as_str);
    let size: u32 = args.get(1).map_or(Ok(256), |s| s.parse())?;
    let shot = testkit::scenes::cornell_mirror_glass(size, size);
    let view = shot.view()?;
    let tracer = Tracer::new(&shot.scene, TraceOptions::default())?;
    let t = std::time::Instant::now();
    let traced = tracer.render(&view);
    let c = traced.counts;
    println!(
        "{} rays in {:.0} ms: {} primary, {} shadow, {} reflection, {} refraction",
        c.rays(),
        t.elapsed().as_secs_f64() * 1e3,
        c.primary,
        c.shadow,
        c.reflection,
        c.refraction
    );
    raster_io::write_image(Path::new(out), &traced.image)?;
    println!("wrote {out}");
    Ok(())
}
