//! Draw the hidden-line drawing of a scene to SVG with Appel's quantitative invisibility
//! (visible edges solid, hidden ones dashed), and check it against the z-buffer's visible
//! set of the same view.
//!
//! `cargo run --release -p visibility-object --example hidden_lines -- [SCENE.toml] [OUT.svg]`
//! (default: the embedded Platonic solids).

use std::path::Path;

use raster_core::{EdgeSelection, HiddenLine, HiddenSurface};
use visibility_object::Appel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shot = match args.first() {
        Some(p) => raster_io::load_scene(Path::new(p))?.shot,
        None => testkit::scenes::embedded("platonic_solids", 640, 480).ok_or("embedded model")?,
    };
    let view = shot.view()?;
    let appel = Appel {
        edges: EdgeSelection::All,
    };
    if let Some(why) = appel.domain().violation_in(&view) {
        return Err(format!("outside Appel's domain: {why}").into());
    }
    let drawn = appel.render(&view);
    let z = visibility_image::ZBuffer::default().render(&view).visible;
    let check = raster_core::check_lines(&view, &drawn.lines, &z);
    println!("{}", drawn.report);
    println!(
        "visible length {:.1} px, hidden {:.1} px; soundness {:.5}, completeness {:.5}",
        drawn.lines.length(true),
        drawn.lines.length(false),
        check.soundness(),
        check.completeness()
    );
    let out = args.get(1).map_or("hidden_lines.svg", String::as_str);
    let hidden = drawn.lines.polylines(false);
    raster_io::write_svg_lines(
        Path::new(out),
        view.width(),
        view.height(),
        &drawn.lines.polylines(true),
        Some(&hidden),
    )?;
    println!("wrote {out}");
    Ok(())
}
