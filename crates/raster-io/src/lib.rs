//! File formats of the realism renderers: scene TOML, OBJ/MTL (through tobj), colour PNG,
//! id-map PNG, raw f32 depth maps, OpenEXR and SVG.
//!
//! This is the only crate that knows file formats. Every malformed input is an [`IoError`]
//! naming the file and, where known, the line; nothing here panics on bad input, and every
//! output is written atomically.
//!
//! ```
//! use std::path::Path;
//! use raster_io::{Memory, load_scene_from};
//!
//! let obj = "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
//! let mtl = "newmtl m\nKd 0.5 0.5 0.5\n";
//! let toml = r#"
//! [camera]
//! eye = [0.0, 0.0, 3.0]
//! target = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]
//! projection = "perspective"
//! fovy = 45.0
//! near = 0.5
//! far = 10.0
//! [image]
//! width = 32
//! height = 32
//! [[mesh]]
//! path = "t.obj"
//! "#;
//! let src = Memory::new().with("s/t.obj", obj).with("s/t.mtl", mtl).with("s/scene.toml", toml);
//! let loaded = load_scene_from(&src, Path::new("s/scene.toml"))?;
//! assert_eq!(loaded.shot.scene.face_count(), 1);
//! // A typo is an error that names the file and the line.
//! let bad = Memory::new().with("b.toml", toml.replace("fovy", "fov"));
//! let err = load_scene_from(&bad, Path::new("b.toml")).unwrap_err();
//! assert!(err.to_string().starts_with("b.toml:7:"), "{err}");
//! # Ok::<(), raster_io::IoError>(())
//! ```

pub mod error;
pub mod images;
pub mod obj;
pub mod scene_toml;
pub mod solution;
pub mod source;
pub mod svg;

pub use error::{IoError, IoErrorKind};
pub use images::{
    PngRows, read_depth, read_exr, read_ids_png, read_png_rgb8, write_atomic, write_depth,
    write_exr, write_ids_png, write_image, write_png_linear, write_png_rgb8, write_png_streamed,
};
pub use obj::{load_obj, obj_text, write_obj};
pub use scene_toml::{LoadedScene, load_scene, load_scene_from};
pub use solution::{SolutionFile, SolutionPatch, read_solution, write_solution};
pub use source::{FileSystem, MAX_INPUT_BYTES, Memory, Source};
pub use svg::{SvgRegion, write_svg_lines, write_svg_polygons};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
