//! Saved radiosity solutions: the patches (corners, face id, area), each patch's radiosity
//! and its display values at the corners, as line-oriented text, so a solution can be
//! displayed from other views without solving again.
//!
//! ```text
//! realism-radiosity 1
//! vertices 3
//! patches 1
//! v 0 0 0            (one line per vertex: x y z, shortest round-trip decimals)
//! v 1 0 0
//! v 0 1 0
//! p 7 0 1 2 0.5 0.1 0.2 0.3 0.1 0.2 0.3 0.1 0.2 0.3 0.1 0.2 0.3
//! ```
//!
//! A patch line is `p FACE A B C AREA R G B` and then the RGB of corners A, B and C. Every
//! value is checked on reading; an error names the file and the line.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{IoError, IoErrorKind};
use crate::source::{Source, read_text};

/// One saved patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionPatch {
    /// Corners: indices into [`SolutionFile::positions`].
    pub vertices: [u32; 3],
    /// The scene face it belongs to.
    pub face: u32,
    /// Area.
    pub area: f64,
    /// Radiosity, linear RGB.
    pub radiosity: [f32; 3],
    /// The display's values at its corners, linear RGB.
    pub corners: [[f32; 3]; 3],
}

/// A saved solution.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolutionFile {
    /// Patch corners.
    pub positions: Vec<[f64; 3]>,
    /// Patches.
    pub patches: Vec<SolutionPatch>,
}

const MAGIC: &str = "realism-radiosity 1";

/// Writes `s` to `path` whole or not at all.
///
/// # Errors
/// When the file cannot be written.
pub fn write_solution(path: &Path, s: &SolutionFile) -> Result<(), IoError> {
    let mut t = format!(
        "{MAGIC}\nvertices {}\npatches {}\n",
        s.positions.len(),
        s.patches.len()
    );
    for p in &s.positions {
        let _ = writeln!(t, "v {} {} {}", p[0], p[1], p[2]);
    }
    for p in &s.patches {
        let _ = write!(
            t,
            "p {} {} {} {} {} {} {} {}",
            p.face,
            p.vertices[0],
            p.vertices[1],
            p.vertices[2],
            p.area,
            p.radiosity[0],
            p.radiosity[1],
            p.radiosity[2]
        );
        for c in &p.corners {
            let _ = write!(t, " {} {} {}", c[0], c[1], c[2]);
        }
        t.push('\n');
    }
    crate::images::write_atomic(path, t.as_bytes())
}

/// Reads a solution written by [`write_solution`].
///
/// # Errors
/// When the file cannot be read, is not a solution, or has a malformed or inconsistent line
/// (the error names the line).
pub fn read_solution(source: &dyn Source, path: &Path) -> Result<SolutionFile, IoError> {
    let text = read_text(source, path)?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let bad = |ln: usize, m: &str| IoError::at(path, ln, m.to_owned());
    match lines.next() {
        Some((_, l)) if l == MAGIC => {}
        Some((ln, _)) => {
            return Err(bad(
                ln,
                &format!("not a radiosity solution: expected `{MAGIC}`"),
            ));
        }
        None => {
            return Err(IoError::file(path, "empty file: not a radiosity solution")
                .with_kind(IoErrorKind::Syntax));
        }
    }
    let mut count = |key: &str| -> Result<usize, IoError> {
        let (ln, l) = lines.next().ok_or_else(|| {
            IoError::file(path, format!("missing `{key} N`")).with_kind(IoErrorKind::Syntax)
        })?;
        l.strip_prefix(key)
            .and_then(|r| r.trim().parse().ok())
            .filter(|&n: &usize| n <= 50_000_000)
            .ok_or_else(|| bad(ln, &format!("expected `{key} N`")))
    };
    let nv = count("vertices")?;
    let np = count("patches")?;
    let mut s = SolutionFile::default();
    for (ln, l) in lines {
        if l.is_empty() {
            continue;
        }
        let mut w = l.split_whitespace();
        match w.next() {
            Some("v") => {
                let v: Vec<f64> = w
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad(ln, "a vertex needs 3 numbers"))?;
                if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                    return Err(bad(ln, "a vertex needs 3 finite numbers"));
                }
                if v.iter().any(|x| x.abs() > f64::from(f32::MAX)) {
                    return Err(
                        bad(ln, "a vertex coordinate is beyond the f32 range of scenes")
                            .with_kind(IoErrorKind::Limit),
                    );
                }
                s.positions.push([v[0], v[1], v[2]]);
            }
            Some("p") => {
                let f: Vec<&str> = w.collect();
                if f.len() != 17 {
                    return Err(bad(ln, "a patch needs face, 3 corners, area and 12 values"));
                }
                let int = |x: &str| {
                    x.parse::<u32>()
                        .map_err(|_| bad(ln, &format!("`{x}` is not an index")))
                };
                let num = |x: &str| {
                    x.parse::<f32>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| bad(ln, &format!("`{x}` is not a finite number")))
                };
                let vertices = [int(f[1])?, int(f[2])?, int(f[3])?];
                if vertices.iter().any(|&v| v as usize >= nv) {
                    return Err(bad(ln, &format!("a corner index is not below {nv}")));
                }
                let area = f[4]
                    .parse::<f64>()
                    .ok()
                    .filter(|a| a.is_finite() && *a >= 0.0)
                    .ok_or_else(|| bad(ln, "the area must be a finite number at least 0"))?;
                let mut vals = [0.0f32; 12];
                for k in 0..12 {
                    vals[k] = num(f[5 + k])?;
                }
                s.patches.push(SolutionPatch {
                    vertices,
                    face: int(f[0])?,
                    area,
                    radiosity: [vals[0], vals[1], vals[2]],
                    corners: [
                        [vals[3], vals[4], vals[5]],
                        [vals[6], vals[7], vals[8]],
                        [vals[9], vals[10], vals[11]],
                    ],
                });
            }
            _ => return Err(bad(ln, "expected a `v` or `p` line")),
        }
    }
    if s.positions.len() != nv || s.patches.len() != np {
        return Err(IoError::file(
            path,
            format!(
                "{} vertices and {} patches, but the header says {nv} and {np}",
                s.positions.len(),
                s.patches.len()
            ),
        ));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Memory;

    #[test]
    fn a_solution_reads_back_as_written_and_bad_lines_are_named() {
        let s = SolutionFile {
            positions: vec![[0.0, 0.1, 1.0 / 3.0], [1e-30, 2.0, 3.0], [4.0, 5.0, 6.5]],
            patches: vec![SolutionPatch {
                vertices: [0, 1, 2],
                face: 7,
                area: 0.25,
                radiosity: [0.5, 0.125, 1.0 / 3.0],
                corners: [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]],
            }],
        };
        let dir = std::env::temp_dir().join(format!("realism-solution-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("s.rad");
        write_solution(&p, &s).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let m = Memory::new().with("s.rad", text.as_str());
        assert_eq!(read_solution(&m, Path::new("s.rad")).unwrap(), s);
        let broken = text.replace("p 7 0 1 2", "p 7 0 1 9");
        let m = Memory::new().with("s.rad", broken.as_str());
        let e = read_solution(&m, Path::new("s.rad")).unwrap_err();
        assert_eq!(e.line, Some(7), "{e}");
        let far = text.replacen("v 0 0.1", "v 1e300 0.1", 1);
        let m = Memory::new().with("s.rad", far.as_str());
        let e = read_solution(&m, Path::new("s.rad")).unwrap_err();
        assert!(e.line == Some(4) && e.message.contains("f32"), "{e}");
        let m = Memory::new().with("s.rad", "hello\n");
        assert_eq!(
            read_solution(&m, Path::new("s.rad")).unwrap_err().line,
            Some(1)
        );
    }
}
