//! The scene TOML of CONVENTIONS.md: camera, image size, meshes, ambient and lights, and
//! an optional boolean operation (`[csg] op = "union" | "intersection" | "difference"`,
//! `a` and `b` naming two objects of the meshes).
//! Unknown keys are errors; every error names the file and the line.

use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use raster_core::{Camera, Light, Projection, SceneBuilder, Shot};
use serde::Deserialize;
use toml::Spanned;

use crate::error::line_of;
use crate::error::{IoError, IoErrorKind};
use crate::obj::load_obj;
use crate::source::{FileSystem, Source, read_text};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    camera: Spanned<CameraToml>,
    image: Spanned<ImageToml>,
    mesh: Vec<Spanned<MeshToml>>,
    #[serde(default)]
    lighting: Option<LightingToml>,
    #[serde(default)]
    light: Vec<Spanned<LightToml>>,
    #[serde(default)]
    csg: Option<Spanned<CsgToml>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CsgToml {
    op: String,
    a: String,
    b: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraToml {
    eye: [f64; 3],
    target: [f64; 3],
    up: [f64; 3],
    projection: String,
    fovy: Option<f64>,
    height: Option<f64>,
    near: f64,
    far: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageToml {
    width: u32,
    height: u32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshToml {
    path: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightingToml {
    ambient: [f32; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightToml {
    kind: String,
    position: Option<[f32; 3]>,
    direction: Option<[f32; 3]>,
    intensity: [f32; 3],
    attenuation: Option<[f32; 3]>,
}

/// A loaded scene file: the shot it describes and where its parts came from.
#[derive(Debug, Clone)]
pub struct LoadedScene {
    /// Scene, camera and image size.
    pub shot: Shot,
    /// The scene file.
    pub path: PathBuf,
    /// The OBJ files, in order.
    pub meshes: Vec<PathBuf>,
}

/// Loads a scene file from the file system.
///
/// # Errors
/// As [`load_scene_from`].
pub fn load_scene(path: &Path) -> Result<LoadedScene, IoError> {
    load_scene_from(&FileSystem, path)
}

/// Loads a scene file from `source` (mesh paths are relative to the scene file).
///
/// # Errors
/// The operating system's kind when the scene file, a mesh or an MTL file cannot be read
/// (a missing mesh is reported at the scene file's line that names it),
/// [`IoErrorKind::Syntax`] with the line for malformed TOML, OBJ or MTL or an unknown key,
/// [`IoErrorKind::Invalid`] for a scene the scene builder refuses or one without meshes.
pub fn load_scene_from(source: &dyn Source, path: &Path) -> Result<LoadedScene, IoError> {
    let text = read_text(source, path)?;
    let at = |span: Range<usize>, msg: String| IoError::at(path, line_of(&text, span.start), msg);
    let doc: SceneToml = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| line_of(&text, s.start));
        IoError {
            kind: IoErrorKind::Syntax,
            path: path.to_path_buf(),
            line,
            message: e.message().trim().to_owned(),
        }
    })?;
    // Camera.
    let cspan = doc.camera.span();
    let c = doc.camera.into_inner();
    let projection = match c.projection.as_str() {
        "perspective" => {
            if c.height.is_some() {
                return Err(at(
                    cspan,
                    "camera: `height` is for orthographic cameras; use `fovy`".into(),
                ));
            }
            Projection::Perspective {
                fovy_deg: c.fovy.ok_or_else(|| {
                    at(
                        cspan.clone(),
                        "camera: a perspective camera needs `fovy`".into(),
                    )
                })?,
            }
        }
        "orthographic" => {
            if c.fovy.is_some() {
                return Err(at(
                    cspan,
                    "camera: `fovy` is for perspective cameras; use `height`".into(),
                ));
            }
            Projection::Orthographic {
                height: c.height.ok_or_else(|| {
                    at(
                        cspan.clone(),
                        "camera: an orthographic camera needs `height`".into(),
                    )
                })?,
            }
        }
        other => {
            return Err(at(
                cspan,
                format!(
                    "camera: projection must be \"perspective\" or \"orthographic\", not {other:?}"
                ),
            ));
        }
    };
    let camera = Camera::new(
        DVec3::from(c.eye),
        DVec3::from(c.target),
        DVec3::from(c.up),
        projection,
        c.near,
        c.far,
    )
    .map_err(|e| at(cspan.clone(), e.to_string()))?;
    // Image.
    let ispan = doc.image.span();
    let img = doc.image.into_inner();
    raster_core::View::check_size(img.width, img.height).map_err(|e| at(ispan, e.to_string()))?;
    // Meshes.
    if doc.mesh.is_empty() {
        return Err(IoError::file(path, "the scene has no [[mesh]]"));
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut builder = SceneBuilder::new();
    let mut meshes = Vec::new();
    for m in doc.mesh {
        let mspan = m.span();
        let mp = dir.join(&m.get_ref().path);
        load_obj(source, &mp, &mut builder).map_err(|e| {
            if e.path == mp && e.line.is_none() && e.message.starts_with("cannot read") {
                at(
                    mspan.clone(),
                    format!("mesh {}: {}", mp.display(), e.message),
                )
                .with_kind(e.kind)
            } else {
                e
            }
        })?;
        meshes.push(mp);
    }
    // Lighting.
    if let Some(l) = doc.lighting {
        if l.ambient.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(IoError::file(
                path,
                "lighting: ambient must be finite and non-negative",
            ));
        }
        builder.ambient(Vec3::from(l.ambient));
    }
    for l in doc.light {
        let span = l.span();
        let l = l.into_inner();
        let finite = |v: [f32; 3]| v.iter().all(|x| x.is_finite());
        if !finite(l.intensity) || l.intensity.iter().any(|&x| x < 0.0) {
            return Err(at(
                span,
                "light: intensity must be finite and non-negative".into(),
            ));
        }
        let light = match l.kind.as_str() {
            "point" => {
                if l.direction.is_some() {
                    return Err(at(span, "light: a point light has no `direction`".into()));
                }
                let position = l.position.ok_or_else(|| {
                    at(span.clone(), "light: a point light needs `position`".into())
                })?;
                let attenuation = l.attenuation.unwrap_or([1.0, 0.0, 0.0]);
                if !finite(position) || !finite(attenuation) || attenuation.iter().any(|&x| x < 0.0)
                {
                    return Err(at(
                        span,
                        "light: position and attenuation must be finite (attenuation non-negative)"
                            .into(),
                    ));
                }
                Light::Point {
                    position: Vec3::from(position),
                    intensity: Vec3::from(l.intensity),
                    attenuation: Vec3::from(attenuation),
                }
            }
            "directional" => {
                if l.position.is_some() || l.attenuation.is_some() {
                    return Err(at(
                        span,
                        "light: a directional light has only `direction` and `intensity`".into(),
                    ));
                }
                let d = l.direction.ok_or_else(|| {
                    at(
                        span.clone(),
                        "light: a directional light needs `direction`".into(),
                    )
                })?;
                if !finite(d) || Vec3::from(d) == Vec3::ZERO {
                    return Err(at(
                        span,
                        "light: direction must be finite and not zero".into(),
                    ));
                }
                Light::Directional {
                    direction: Vec3::from(d),
                    intensity: Vec3::from(l.intensity),
                }
            }
            other => {
                return Err(at(
                    span,
                    format!("light: kind must be \"point\" or \"directional\", not {other:?}"),
                ));
            }
        };
        builder.light(light);
    }
    if let Some(c) = doc.csg {
        let span = c.span();
        let c = c.into_inner();
        let op = match c.op.as_str() {
            "union" => raster_core::CsgOp::Union,
            "intersection" => raster_core::CsgOp::Intersection,
            "difference" => raster_core::CsgOp::Difference,
            other => {
                return Err(at(
                    span,
                    format!(
                        "csg: op must be \"union\", \"intersection\" or \"difference\", not {other:?}"
                    ),
                ));
            }
        };
        let find = |name: &str| -> Result<u32, IoError> {
            let hits: Vec<usize> = builder
                .objects()
                .iter()
                .enumerate()
                .filter(|(_, o)| o.name == name)
                .map(|(i, _)| i)
                .collect();
            match hits[..] {
                [i] => Ok(i as u32),
                [] => Err(at(
                    span.clone(),
                    format!("csg: no object named {name:?} in the meshes"),
                )),
                _ => Err(at(
                    span.clone(),
                    format!("csg: {} objects are named {name:?}", hits.len()),
                )),
            }
        };
        let (a, b) = (find(&c.a)?, find(&c.b)?);
        if a == b {
            return Err(at(
                span,
                "csg: `a` and `b` must be two different objects".into(),
            ));
        }
        builder.csg(raster_core::Csg { op, a, b });
    }
    let scene = builder
        .build()
        .map_err(|e| IoError::file(path, e.to_string()))?;
    Ok(LoadedScene {
        shot: Shot {
            scene,
            camera,
            width: img.width,
            height: img.height,
        },
        path: path.to_path_buf(),
        meshes,
    })
}
