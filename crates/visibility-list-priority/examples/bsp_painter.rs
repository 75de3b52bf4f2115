//! Build a BSP tree of a scene once, paint it back to front for the view (the painter's
//! algorithm with an exact order), and check the result against the z-buffer.
//!
//! `cargo run --release -p visibility-list-priority --example bsp_painter -- [SCENE.toml] [OUT.png]`
//! (default: the embedded Cornell box).

use std::path::Path;

use raster_core::HiddenSurface;
use visibility_list_priority::Bsp;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shot = match args.first() {
        Some(p) => raster_io::load_scene(Path::new(p))?.shot,
        None => testkit::scenes::cornell_box(320, 320),
    };
    let view = shot.view()?;
    let bsp = Bsp::default();
    let painted = bsp.render_checked(&view)?;
    let z = visibility_image::ZBuffer::default().render(&view).visible;
    let cmp = painted.visible.compare(&z, &view);
    println!("{}", painted.report);
    println!(
        "against the z-buffer: equal {}, ties {}, mismatches {}",
        cmp.equal,
        cmp.ties(),
        cmp.mismatches
    );
    let out = args.get(1).map_or("bsp_painter.ids.png", String::as_str);
    raster_io::write_ids_png(Path::new(out), painted.visible.ids())?;
    println!("wrote {out}");
    Ok(())
}
