//! Where a user starts: load a scene (default: the embedded Cornell box), compute its visible
//! set with the z-buffer and with ray casting, compare them, and write the id map.
//!
//! `cargo run --release -p visibility-image --example visible_set -- [SCENE.toml] [OUT.png]`

use std::path::Path;

use raster_core::HiddenSurface;
use visibility_image::{RayCast, ZBuffer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shot = match args.first() {
        Some(p) => raster_io::load_scene(Path::new(p))?.shot,
        None => testkit::scenes::cornell_box(256, 256),
    };
    let view = shot.view()?;
    let z = ZBuffer::default().render(&view);
    let r = RayCast.render(&view);
    let cmp = z.visible.compare(&r.visible, &view);
    println!("z-buffer: {}", z.report);
    println!("ray casting: {}", r.report);
    println!(
        "equal {}, ties {}, mismatches {}",
        cmp.equal,
        cmp.ties(),
        cmp.mismatches
    );
    let out = args.get(1).map_or("visible_set.ids.png", String::as_str);
    raster_io::write_ids_png(Path::new(out), z.visible.ids())?;
    println!("wrote {out}");
    Ok(())
}
