//! The scenes in the repository's `scenes/` folder are the ones testkit generates (so a
//! change to either is seen), and they load and render as the README says.

use std::path::Path;

#[test]
fn the_mirror_and_glass_cornell_box_file_is_the_generated_scene() {
    file_is_generated(
        "cornell_mirror_glass",
        &testkit::scenes::cornell_mirror_glass(512, 512),
    );
}

#[test]
fn the_tinted_shadows_file_is_the_generated_scene() {
    file_is_generated("tinted_shadows", &testkit::scenes::tinted_shadows(384, 384));
}

/// `scenes/NAME.toml` (with its OBJ and MTL) is `generated`: the same faces, materials,
/// objects, lights, camera and size, and the OBJ and MTL are what raster-io writes for it.
fn file_is_generated(name: &str, generated: &raster_core::Shot) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/{name}.toml"));
    let loaded = raster_io::load_scene(&path)
        .expect("the repository's scene loads")
        .shot;
    let (a, b) = (&loaded.scene, &generated.scene);
    // The loader numbers positions in its own order: compare faces by their corners.
    assert_eq!(a.face_count(), b.face_count());
    for f in 0..a.face_count() as u32 {
        let corners = |s: &raster_core::Scene| -> Vec<glam::Vec3> {
            s.face_vertices(f)
                .iter()
                .map(|&i| s.positions()[i as usize])
                .collect()
        };
        assert_eq!(corners(a), corners(b), "face {f}");
        assert_eq!(a.face_material(f), b.face_material(f), "face {f}");
    }
    assert_eq!(a.objects(), b.objects());
    assert_eq!(a.lights(), b.lights());
    assert_eq!(a.ambient(), b.ambient());
    assert_eq!(loaded.camera, generated.camera);
    assert_eq!(
        (loaded.width, loaded.height),
        (generated.width, generated.height)
    );
    // And the file is what raster-io writes for it, byte for byte.
    let (obj, mtl) = raster_io::obj_text(b, &format!("{name}.mtl"));
    let dir = path.parent().unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join(format!("{name}.obj"))).unwrap(),
        obj
    );
    assert_eq!(
        std::fs::read_to_string(dir.join(format!("{name}.mtl"))).unwrap(),
        mtl
    );
}
