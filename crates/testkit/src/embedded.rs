//! The embedded models (data/README.md: sources and licences), loaded through raster-io from
//! memory, so the main job and the tests need no files.

use std::path::Path;

use raster_io::{LoadedScene, Memory, load_scene_from};

/// `(name, scene toml, obj, mtl)` of every embedded model.
pub const MODELS: [(&str, &str, &str, &str); 4] = [
    (
        "cornell_box",
        include_str!("../data/cornell_box.toml"),
        include_str!("../data/cornell_box.obj"),
        include_str!("../data/cornell_box.mtl"),
    ),
    (
        "platonic_solids",
        include_str!("../data/platonic_solids.toml"),
        include_str!("../data/platonic_solids.obj"),
        include_str!("../data/platonic_solids.mtl"),
    ),
    (
        "chamfer_cube",
        include_str!("../data/chamfer_cube.toml"),
        include_str!("../data/chamfer_cube.obj"),
        include_str!("../data/chamfer_cube.mtl"),
    ),
    (
        "spot",
        include_str!("../data/spot.toml"),
        include_str!("../data/spot.obj"),
        include_str!("../data/spot.mtl"),
    ),
];

/// Loads embedded model `name` (as in [`MODELS`]); None for an unknown name.
///
/// # Panics
/// If an embedded file does not load: a build defect, covered by this crate's tests.
#[must_use]
pub fn load(name: &str) -> Option<LoadedScene> {
    let (_, toml, obj, mtl) = MODELS.iter().find(|m| m.0 == name)?;
    let dir = format!("<embedded>/{name}");
    let src = Memory::new()
        .with(format!("{dir}/{name}.toml"), *toml)
        .with(format!("{dir}/{name}.obj"), *obj)
        .with(format!("{dir}/{name}.mtl"), *mtl);
    let path = format!("{dir}/{name}.toml");
    Some(load_scene_from(&src, Path::new(&path)).unwrap_or_else(|e| panic!("embedded model: {e}")))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_embedded_model_loads() {
        for (name, ..) in super::MODELS {
            let s = super::load(name).unwrap();
            assert!(s.shot.scene.face_count() > 0, "{name}");
        }
        assert!(super::load("nope").is_none());
    }
}
