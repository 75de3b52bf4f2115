//! Finding scenes and the workspace's folders: a path to a scene file, a name of an
//! embedded model, or the default suite; the workspace root, `../shared/models` and the
//! default output folder. A leaf: it imports nothing of this crate.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use raster_core::Shot;

/// The workspace root (xtask lives one level below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf()
}

/// Default output folder: `out/` in the workspace root.
pub fn out_dir() -> PathBuf {
    root().join("out")
}

/// `../shared/models` beside the workspace, when present.
pub fn shared_models() -> Option<PathBuf> {
    let p = root().join("..").join("shared").join("models");
    p.is_dir().then_some(p)
}

/// A scene to run: its name and shot.
#[derive(Debug, Clone)]
pub struct NamedShot {
    /// Name for tables and file names.
    pub name: String,
    /// The shot.
    pub shot: Shot,
}

impl NamedShot {
    /// Loads the scene file `path`, named by its file stem (`scene` where it has none).
    pub fn load(path: &Path) -> Result<NamedShot> {
        let l = raster_io::load_scene(path)?;
        let name = path
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        Ok(NamedShot { name, shot: l.shot })
    }

    /// This scene with its image size set: the width and the height each where given (else
    /// the scene's own).
    pub fn sized(self, width: Option<u32>, height: Option<u32>) -> NamedShot {
        NamedShot {
            shot: sized(self.shot, width, height),
            ..self
        }
    }
}

/// `shot` with its image size set: the width and the height each where given (else its own).
pub fn sized(mut shot: Shot, width: Option<u32>, height: Option<u32>) -> Shot {
    if let Some(w) = width {
        shot.width = w;
    }
    if let Some(h) = height {
        shot.height = h;
    }
    shot
}

/// Loads the scene file `path` at `width` x `height`: the one call for a scene file at a
/// size of the caller's.
pub fn load_shot(path: &Path, width: u32, height: u32) -> Result<Shot> {
    Ok(sized(
        raster_io::load_scene(path)?.shot,
        Some(width),
        Some(height),
    ))
}

/// Loads `arg`: a TOML path, the name of an embedded model (`cornell_box`, `cornell-box`), or
/// of a generated case of the verify suite (`csg-difference`, 512x512) or of the CSG oracle's
/// cases (`csg-bore`: `testkit::scenes::csg_cases`).
pub fn resolve(arg: &str) -> Result<NamedShot> {
    let key = arg.replace('-', "_");
    if let Some(l) = testkit::embedded::load(&key) {
        return Ok(NamedShot {
            name: key,
            shot: l.shot,
        });
    }
    let path = Path::new(arg);
    if !path.exists() {
        // The generated cases of the verify suite, by name.
        if let Some(c) = testkit::scenes::generated(512, 512)
            .into_iter()
            .chain(testkit::scenes::csg_cases(512, 512))
            .chain(testkit::scenes::dense(512, 512))
            .chain([testkit::scenes::Case {
                name: "wide-angle-box".into(),
                shot: testkit::scenes::wide_angle_box(512, 512),
            }])
            .find(|c| c.name == arg)
        {
            return Ok(NamedShot {
                name: c.name,
                shot: c.shot,
            });
        }
        let names: Vec<&str> = testkit::embedded::MODELS.iter().map(|m| m.0).collect();
        let generated: Vec<String> = testkit::scenes::generated(1, 1)
            .into_iter()
            .chain(testkit::scenes::csg_cases(1, 1))
            .chain(testkit::scenes::dense(1, 1))
            .chain([testkit::scenes::Case {
                name: "wide-angle-box".into(),
                shot: testkit::scenes::wide_angle_box(1, 1),
            }])
            .map(|c| c.name)
            .collect();
        anyhow::bail!(
            "{arg}: no such scene file, nor an embedded model (embedded: {}; generated: {})",
            names.join(", "),
            generated.join(", ")
        );
    }
    NamedShot::load(path)
}

/// The scene files of `../shared/models`, sorted by name.
pub fn shared_scene_files() -> Result<Vec<PathBuf>> {
    let Some(dir) = shared_models() else {
        return Ok(Vec::new());
    };
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    Ok(v)
}

/// The core of the suite, always there: the embedded models at their own scene size and the
/// generated cases at `size` (the minimum runs of each method count these,
/// `Method::min_core_runs`).
pub fn core_suite(size: u32) -> Vec<NamedShot> {
    let mut v: Vec<NamedShot> = testkit::embedded::MODELS
        .iter()
        .map(|(name, ..)| NamedShot {
            name: name.replace('_', "-"),
            shot: testkit::embedded::load(name).expect("embedded").shot,
        })
        .collect();
    v.extend(
        testkit::scenes::generated(size, size)
            .into_iter()
            .map(|c| NamedShot {
                name: c.name,
                shot: c.shot,
            }),
    );
    v
}
