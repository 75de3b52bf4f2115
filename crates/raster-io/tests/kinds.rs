//! Every `IoError` carries a kind a caller can match: not found, permission, syntax (with the
//! line), unsupported, limit, invalid, each checked on real input.

use std::path::Path;

use raster_core::Buffer;
use raster_io::{IoErrorKind, Memory, load_scene, load_scene_from, read_solution, write_image};

const CAMERA: &str = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\nprojection = \"perspective\"\nfovy = 45\nnear = 0.1\nfar = 10\n\n[image]\nwidth = 8\nheight = 8\n\n";

#[test]
fn a_missing_scene_or_mesh_is_not_found() {
    let e = load_scene(Path::new("/no/such/dir/scene.toml")).unwrap_err();
    assert_eq!(e.kind, IoErrorKind::NotFound, "{e}");
    let mem = Memory::new().with(
        "s/a.toml",
        format!("{CAMERA}[[mesh]]\npath = \"missing.obj\"\n"),
    );
    let e = load_scene_from(&mem, Path::new("s/a.toml")).unwrap_err();
    assert_eq!(e.kind, IoErrorKind::NotFound, "{e}");
    // The error points at the scene's line that names the mesh.
    assert_eq!(e.path, Path::new("s/a.toml"));
    assert!(e.line.is_some(), "{e}");
}

#[test]
fn malformed_files_are_syntax_errors_with_their_line() {
    let mem = Memory::new()
        .with("s/b.toml", format!("{CAMERA}[[mesh]]\npath = \"m.obj\"\n"))
        .with("s/m.obj", "v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n");
    let e = load_scene_from(&mem, Path::new("s/b.toml")).unwrap_err();
    assert_eq!((e.kind, e.line), (IoErrorKind::Syntax, Some(3)), "{e}");
    assert_eq!(e.path, Path::new("s/m.obj"));
    let mem = Memory::new().with("s/c.toml", "[camera\n");
    let e = load_scene_from(&mem, Path::new("s/c.toml")).unwrap_err();
    assert_eq!((e.kind, e.line), (IoErrorKind::Syntax, Some(1)), "{e}");
    let mem = Memory::new().with("s/d.toml", vec![b'a', b'\n', 0xff, b'\n']);
    let e = load_scene_from(&mem, Path::new("s/d.toml")).unwrap_err();
    assert_eq!((e.kind, e.line), (IoErrorKind::Syntax, Some(2)), "{e}");
}

#[test]
fn a_scene_without_meshes_is_invalid() {
    let mem = Memory::new().with("s/e.toml", format!("mesh = []\n{CAMERA}"));
    let e = load_scene_from(&mem, Path::new("s/e.toml")).unwrap_err();
    assert_eq!(e.kind, IoErrorKind::Invalid, "{e}");
}

#[test]
fn an_unknown_image_type_is_unsupported_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("out.bmp");
    let img = Buffer::new(2, 2, [0.5f32; 3]);
    let e = write_image(&p, &img).unwrap_err();
    assert_eq!(e.kind, IoErrorKind::Unsupported, "{e}");
    assert!(!p.exists());
}

#[test]
fn values_beyond_f32_and_oversized_files_are_limits() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.rad");
    let s = raster_io::SolutionFile {
        positions: vec![[0.5, 0.0, 0.0]],
        patches: Vec::new(),
    };
    raster_io::write_solution(&p, &s).unwrap();
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("v 0.5 0 0", "v 1e300 0 0");
    let mem = Memory::new().with("s.rad", text);
    let e = read_solution(&mem, Path::new("s.rad")).unwrap_err();
    assert_eq!(e.kind, IoErrorKind::Limit, "{e}");
    let big = std::io::Error::new(std::io::ErrorKind::FileTooLarge, "over the cap");
    assert_eq!(IoErrorKind::of(&big), IoErrorKind::Limit);
}

#[test]
fn operating_system_kinds_map() {
    use std::io::{Error, ErrorKind};
    assert_eq!(
        IoErrorKind::of(&Error::from(ErrorKind::NotFound)),
        IoErrorKind::NotFound
    );
    assert_eq!(
        IoErrorKind::of(&Error::from(ErrorKind::PermissionDenied)),
        IoErrorKind::PermissionDenied
    );
    assert_eq!(
        IoErrorKind::of(&Error::from(ErrorKind::StorageFull)),
        IoErrorKind::Os
    );
    // A directory where a file is expected: not readable as a scene.
    let dir = tempfile::tempdir().unwrap();
    let e = load_scene(dir.path()).unwrap_err();
    assert_ne!(e.kind, IoErrorKind::Syntax, "{e}");
}
