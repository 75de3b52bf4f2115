//! The corpus of hand-made malformed files (tests/data/malformed): each must give exactly
//! its error, naming the file and, where known, the line; none may panic.

use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/malformed")
}

/// Loads `case.toml` and checks the error against `expected`, in which `{dir}` stands for
/// the corpus folder.
fn check(case: &str, expected: &str) {
    let path = dir().join(format!("{case}.toml"));
    let got = match raster_io::load_scene(&path) {
        Ok(_) => "loaded".to_owned(),
        Err(e) => e.to_string(),
    };
    let want = expected.replace("{dir}", &dir().display().to_string());
    assert_eq!(got, want, "case {case}");
}

#[test]
fn the_good_scene_loads() {
    check("good", "loaded");
}

#[test]
fn toml_errors() {
    check(
        "unknown_key",
        "{dir}/unknown_key.toml:6: unknown field `fov`, expected one of `eye`, `target`, `up`, `projection`, `fovy`, `height`, `near`, `far`",
    );
    check(
        "wrong_type",
        "{dir}/wrong_type.toml:7: invalid type: string \"half\", expected f64",
    );
    check("duplicate_key", "{dir}/duplicate_key.toml:9: duplicate key");
    check(
        "near_after_far",
        "{dir}/near_after_far.toml:1: camera: need 0 < near < far (orthographic: 0 <= near < far), got near = 20, far = 10",
    );
    check(
        "bad_projection",
        "{dir}/bad_projection.toml:1: camera: projection must be \"perspective\" or \"orthographic\", not \"fisheye\"",
    );
    check(
        "zero_width",
        "{dir}/zero_width.toml:10: image size 0x16: width and height must be at least 1",
    );
    check(
        "huge_width",
        "{dir}/huge_width.toml:10: image size 100000x16 is over the cap (16384 a side, 67108864 pixels)",
    );
    check("no_mesh", "{dir}/no_mesh.toml:1: missing field `mesh`");
    check(
        "missing_obj",
        "{dir}/missing_obj.toml:14: mesh {dir}/missing.obj: cannot read: No such file or directory (os error 2)",
    );
    check(
        "syntax",
        "{dir}/syntax.toml:10: unclosed table, expected `]`",
    );
    check(
        "point_without_position",
        "{dir}/point_without_position.toml:17: light: a point light needs `position`",
    );
}

#[test]
fn obj_and_mtl_errors() {
    check(
        "obj_index_out_of_range",
        "{dir}/obj_index_out_of_range.obj:6: position index 9 is out of range (there are 3)",
    );
    check(
        "obj_index_zero",
        "{dir}/obj_index_zero.obj:4: face vertex `0`: position index 0 is invalid (indices start at 1)",
    );
    check(
        "obj_negative_out_of_range",
        "{dir}/obj_negative_out_of_range.obj:4: position index -4 is out of range (there are 3)",
    );
    check(
        "obj_bad_index",
        "{dir}/obj_bad_index.obj:4: face vertex `x`: bad position index",
    );
    check(
        "obj_two_vertex_face",
        "{dir}/obj_two_vertex_face.obj:3: face needs at least 3 vertices, found 2",
    );
    check(
        "obj_nan",
        "{dir}/obj_nan.obj:2: vertex coordinate is not finite: NaN 0 0",
    );
    check(
        "obj_inf",
        "{dir}/obj_inf.obj:2: vertex coordinate is not finite: 1 inf 0",
    );
    check(
        "obj_short_vertex",
        "{dir}/obj_short_vertex.obj:1: vertex needs 3 coordinates, found 2",
    );
    check(
        "obj_bad_float",
        "{dir}/obj_bad_float.obj:2: bad vertex coordinate `abc`",
    );
    check(
        "obj_w_zero",
        "{dir}/obj_w_zero.obj:1: vertex w must be finite and non-zero, found 0",
    );
    check("obj_empty", "{dir}/obj_empty.toml: the scene has no faces");
    check(
        "obj_unknown_material",
        "{dir}/obj_unknown_material.obj:5: usemtl `nosuch`: no such material in the MTL files",
    );
    check(
        "obj_missing_mtl",
        "{dir}/nosuch.mtl: cannot read: No such file or directory (os error 2) (mtllib on line 1 of {dir}/obj_missing_mtl.obj)",
    );
    check(
        "obj_normal_out_of_range",
        "{dir}/obj_normal_out_of_range.obj:5: normal index 2 is out of range (there are 1)",
    );
    check("obj_not_utf8", "{dir}/obj_not_utf8.obj:4: not UTF-8 text");
    check(
        "mtl_bad_float",
        "{dir}/bad_float.mtl:2: Kd: bad number `zz`",
    );
    check(
        "mtl_bad_illum",
        "{dir}/bad_illum.mtl:3: illum needs one integer 0..=255, found `999`",
    );
}

#[test]
fn extremes_load_or_are_refused_clearly() {
    // Coordinates up to the f32 limit and a far plane at 1e30, or at infinity, load.
    check("extreme_coordinates", "loaded");
    check("far_infinite", "loaded");
    let far = raster_io::load_scene(&dir().join("far_infinite.toml")).unwrap();
    assert_eq!(far.shot.camera.far(), f64::INFINITY);
    // Beyond the f32 range: refused, naming the file and line.
    check(
        "obj_out_of_range",
        "{dir}/obj_out_of_range.obj:2: vertex coordinate `1e39` is outside the supported range (|x| <= 3.403e38, the f32 range)",
    );
    check(
        "camera_out_of_range",
        "{dir}/camera_out_of_range.toml:1: camera: eye coordinate 1e39 is outside the supported range (|x| <= 3.403e38, the f32 range of scene positions)",
    );
}

#[test]
fn oversized_and_special_files_are_refused_clearly() {
    // A directory named like a mesh: a read error naming it, not a panic.
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    let good = std::fs::read_to_string(dir().join("good.toml")).unwrap();
    std::fs::write(&scene, good.replace("good.obj", "sub")).unwrap();
    std::fs::create_dir(tmp.path().join("sub")).unwrap();
    let e = raster_io::load_scene(&scene).unwrap_err().to_string();
    assert!(e.contains("sub") && e.contains("cannot read"), "{e}");
    // A sparse file over the input cap is refused before it is read.
    let big = tmp.path().join("big.obj");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(raster_io::MAX_INPUT_BYTES + 1).unwrap();
    std::fs::write(&scene, good.replace("good.obj", "big.obj")).unwrap();
    let e = raster_io::load_scene(&scene).unwrap_err().to_string();
    assert!(e.contains("big.obj") && e.contains("input cap"), "{e}");
}
