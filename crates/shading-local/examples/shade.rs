//! Shade a scene with the local illumination model: flat, Gouraud and Phong shading of the
//! z-buffer's visible set, one PNG each.
//!
//! `cargo run --release -p shading-local --example shade -- [SCENE.toml] [OUT_PREFIX]`
//! (default: the embedded Cornell box).

use std::path::Path;

use raster_core::HiddenSurface;
use shading_local::{ShadeOptions, Shader, Shading};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shot = match args.first() {
        Some(p) => raster_io::load_scene(Path::new(p))?.shot,
        None => testkit::scenes::cornell_box(320, 320),
    };
    let view = shot.view()?;
    let visible = visibility_image::ZBuffer::default().render(&view).visible;
    let prefix = args.get(1).map_or("shade", String::as_str);
    for (name, shading) in [
        ("flat", Shading::Flat),
        ("gouraud", Shading::Gouraud),
        ("phong", Shading::Phong),
    ] {
        let shader = Shader::new(
            &shot.scene,
            ShadeOptions {
                shading,
                ..Default::default()
            },
        )?;
        let shaded = shader.shade(&view, &visible);
        let out = format!("{prefix}-{name}.png");
        raster_io::write_image(Path::new(&out), &shaded.image)?;
        println!("{name}: {} -> {out}", shaded.report);
    }
    Ok(())
}
