//! Load a scene file (TOML with its OBJ and MTL meshes) and print what it holds, or the error
//! with its kind, file and line; then write its meshes back as one OBJ.
//!
//! `cargo run -p raster-io --example scene_info -- [SCENE.toml] [OUT.obj]` (default: a
//! one-triangle scene held in memory).

use std::path::Path;

use raster_io::{IoErrorKind, Memory, load_scene, load_scene_from, write_obj};

const SCENE: &str = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\n\
projection = \"perspective\"\nfovy = 45\nnear = 0.1\nfar = 10\n\n[image]\nwidth = 64\n\
height = 48\n\n[[mesh]]\npath = \"tri.obj\"\n";
const MESH: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let loaded = match args.first() {
        Some(p) => load_scene(Path::new(p)),
        None => load_scene_from(
            &Memory::new()
                .with("mem/scene.toml", SCENE)
                .with("mem/tri.obj", MESH),
            Path::new("mem/scene.toml"),
        ),
    };
    let loaded = match loaded {
        Ok(l) => l,
        Err(e) => {
            // Callers can act on the kind: here, a hint for a missing file.
            if e.kind == IoErrorKind::NotFound {
                eprintln!("hint: paths in a scene file are relative to the scene file");
            }
            return Err(e.into());
        }
    };
    let s = &loaded.shot.scene;
    println!(
        "{} faces, {} triangles, {} positions, {} materials, {} lights; image {}x{}",
        s.face_count(),
        s.triangles().len(),
        s.positions().len(),
        s.materials().len(),
        s.lights().len(),
        loaded.shot.width,
        loaded.shot.height
    );
    let out = args.get(1).map_or("scene_info.obj", String::as_str);
    write_obj(Path::new(out), s)?;
    println!("wrote {out}");
    Ok(())
}
