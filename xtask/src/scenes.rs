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

/// Loads `arg`: a TOML path, the name of an embedded model (`cornell_box`, `cornell-box`), or
/// of a generated case of the verify suite (`csg-difference`, 512x512).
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
            .map(|c| c.name)
            .collect();
        anyhow::bail!(
            "{arg}: no such scene file, nor an embedded model (embedded: {}; generated: {})",
            names.join(", "),
            generated.join(", ")
        );
    }
    let l = raster_io::load_scene(path)?;
    let name = path
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    Ok(NamedShot { name, shot: l.shot })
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
