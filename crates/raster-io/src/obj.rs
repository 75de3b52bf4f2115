//! OBJ and MTL loading through tobj, with a line-numbered pre-scan.
//!
//! tobj 4 reports errors without line numbers and accepts some malformed input silently
//! (faces of fewer than three vertices, `usemtl` of an unknown material), so every file is
//! first scanned here line by line: positions must be 3 finite numbers (with an optional
//! non-zero w, or an RGB colour), faces at least 3 vertex references in range, materials must
//! exist. Then tobj loads it with `triangulate: false` (its fan is wrong for concave faces),
//! and its output is checked against the scan, face by face, so face ids are exactly the
//! file order of `f` records (CONVENTIONS.md).
//!
//! Each MTL file is read and parsed once (scanned, then tobj's MTL parser); a face takes the
//! material of the last `usemtl` before it. When a material name is defined more than once
//! (in one MTL file or across the `mtllib`s of an OBJ), the first definition wins. An absent
//! `Ka` is the material's `Kd`. OBJ normals (`vn`) are kept per face corner when every
//! corner of a face names one; a face where only some corners do has none.

use std::collections::HashMap;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use glam::Vec3;
use raster_core::{Material, SceneBuilder};

use crate::error::{IoError, IoErrorKind};
use crate::source::{Source, read_text};

/// What the pre-scan found.
struct Scan {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    /// For each face: line, resolved 0-based position indices, and normal indices when
    /// every corner has one.
    faces: Vec<(usize, Vec<usize>, Option<Vec<usize>>)>,
    mtllibs: Vec<(usize, String)>,
    usemtl: Vec<(usize, String)>,
}

/// A face as scanned: line, `(v, vt, vn)` references, and the counts of positions,
/// texture coordinates and normals defined before it (for negative references).
type RawFace = (
    usize,
    Vec<(i64, Option<i64>, Option<i64>)>,
    usize,
    usize,
    usize,
);

fn parse_f32(s: &str) -> Option<f32> {
    s.parse::<f32>().ok()
}

fn scan_obj(path: &Path, text: &str) -> Result<Scan, IoError> {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let (mut nt, mut nn) = (0usize, 0usize);
    let mut faces = Vec::new();
    let mut mtllibs = Vec::new();
    let mut usemtl = Vec::new();
    // Forward references are resolved after the scan: keep raw indices first.
    let mut raw_faces: Vec<RawFace> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        let mut words = line.split_whitespace();
        let Some(kw) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        match kw {
            "v" => {
                if rest.len() < 3 {
                    return Err(IoError::at(
                        path,
                        ln,
                        format!("vertex needs 3 coordinates, found {}", rest.len()),
                    ));
                }
                let mut c = [0f32; 3];
                for (k, w) in rest[..3].iter().enumerate() {
                    c[k] = parse_f32(w).ok_or_else(|| {
                        IoError::at(path, ln, format!("bad vertex coordinate `{w}`"))
                    })?;
                    if c[k].is_infinite() && w.parse::<f64>().is_ok_and(f64::is_finite) {
                        return Err(IoError::at(
                            path,
                            ln,
                            format!(
                                "vertex coordinate `{w}` is outside the supported range (|x| <= {:.3e}, the f32 range)",
                                f32::MAX
                            ),
                        ));
                    }
                }
                match rest.len() {
                    3 => {}
                    4 => {
                        let w = parse_f32(rest[3]).ok_or_else(|| {
                            IoError::at(path, ln, format!("bad vertex w `{}`", rest[3]))
                        })?;
                        if w == 0.0 || !w.is_finite() {
                            return Err(IoError::at(
                                path,
                                ln,
                                format!("vertex w must be finite and non-zero, found {w}"),
                            ));
                        }
                        for x in &mut c {
                            *x /= w;
                        }
                    }
                    6 => {
                        for w in &rest[3..] {
                            parse_f32(w).ok_or_else(|| {
                                IoError::at(path, ln, format!("bad vertex colour `{w}`"))
                            })?;
                        }
                    }
                    n => {
                        return Err(IoError::at(
                            path,
                            ln,
                            format!(
                                "vertex has {n} values; expected 3, 4 (with w) or 6 (with colour)"
                            ),
                        ));
                    }
                }
                if c.iter().any(|x| !x.is_finite()) {
                    return Err(IoError::at(
                        path,
                        ln,
                        format!(
                            "vertex coordinate is not finite: {} {} {}",
                            c[0], c[1], c[2]
                        ),
                    ));
                }
                positions.push(Vec3::from(c));
            }
            "vt" => {
                if rest.len() < 2 || rest.iter().take(2).any(|w| parse_f32(w).is_none()) {
                    return Err(IoError::at(path, ln, "bad texture coordinate"));
                }
                nt += 1;
            }
            "vn" => {
                let c: Vec<f32> = rest.iter().take(3).filter_map(|w| parse_f32(w)).collect();
                if c.len() < 3 || c.iter().any(|x| !x.is_finite()) {
                    return Err(IoError::at(path, ln, "bad normal: needs 3 finite numbers"));
                }
                normals.push(Vec3::new(c[0], c[1], c[2]));
                nn += 1;
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(IoError::at(
                        path,
                        ln,
                        format!("face needs at least 3 vertices, found {}", rest.len()),
                    ));
                }
                let mut refs = Vec::with_capacity(rest.len());
                for w in &rest {
                    let mut parts = w.split('/');
                    let idx = |p: Option<&str>,
                               what: &str,
                               required: bool|
                     -> Result<Option<i64>, IoError> {
                        match p {
                            None | Some("") if !required => Ok(None),
                            None | Some("") => Err(IoError::at(
                                path,
                                ln,
                                format!("face vertex `{w}` has no {what} index"),
                            )),
                            Some(s) => match s.parse::<i64>() {
                                Ok(0) => Err(IoError::at(
                                    path,
                                    ln,
                                    format!(
                                        "face vertex `{w}`: {what} index 0 is invalid (indices start at 1)"
                                    ),
                                )),
                                Ok(v) => Ok(Some(v)),
                                Err(_) => Err(IoError::at(
                                    path,
                                    ln,
                                    format!("face vertex `{w}`: bad {what} index"),
                                )),
                            },
                        }
                    };
                    let v = idx(parts.next(), "position", true)?.expect("required");
                    let t = idx(parts.next(), "texture", false)?;
                    let n = idx(parts.next(), "normal", false)?;
                    if parts.next().is_some() {
                        return Err(IoError::at(
                            path,
                            ln,
                            format!("face vertex `{w}` has too many parts"),
                        ));
                    }
                    refs.push((v, t, n));
                }
                raw_faces.push((ln, refs, positions.len(), nt, nn));
            }
            "mtllib" => {
                let name = line.trim_start()[6..].trim();
                if name.is_empty() {
                    return Err(IoError::at(path, ln, "mtllib without a file name"));
                }
                mtllibs.push((ln, name.to_owned()));
            }
            "usemtl" => {
                let name = line.trim_start()[6..].trim();
                if name.is_empty() {
                    return Err(IoError::at(path, ln, "usemtl without a material name"));
                }
                usemtl.push((ln, name.to_owned()));
            }
            _ => {}
        }
    }
    let (np, nt_all, nn_all) = (positions.len(), nt, nn);
    for (ln, refs, np_now, nt_now, nn_now) in raw_faces {
        let resolve = |i: i64, now: usize, all: usize, what: &str| -> Result<usize, IoError> {
            let r = if i > 0 { i - 1 } else { now as i64 + i };
            let limit = if i > 0 { all } else { now };
            if r < 0 || r as usize >= limit {
                return Err(IoError::at(
                    path,
                    ln,
                    format!("{what} index {i} is out of range (there are {limit})"),
                ));
            }
            Ok(r as usize)
        };
        let mut idx = Vec::with_capacity(refs.len());
        let mut nidx = Vec::with_capacity(refs.len());
        for (v, t, n) in refs {
            idx.push(resolve(v, np_now, np, "position")?);
            if let Some(t) = t {
                resolve(t, nt_now, nt_all, "texture")?;
            }
            if let Some(n) = n {
                nidx.push(resolve(n, nn_now, nn_all, "normal")?);
            }
        }
        let n = (nidx.len() == idx.len()).then_some(nidx);
        faces.push((ln, idx, n));
    }
    Ok(Scan {
        positions,
        normals,
        faces,
        mtllibs,
        usemtl,
    })
}

fn scan_mtl(path: &Path, text: &str) -> Result<(), IoError> {
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        let mut words = line.split_whitespace();
        let Some(kw) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let need = match kw {
            "Ka" | "Kd" | "Ks" | "Ke" => 3,
            "Ns" | "Ni" | "d" | "Tr" => 1,
            "illum" => {
                if rest.len() != 1 || rest[0].parse::<u8>().is_err() {
                    return Err(IoError::at(
                        path,
                        ln,
                        format!(
                            "illum needs one integer 0..=255, found `{}`",
                            rest.join(" ")
                        ),
                    ));
                }
                continue;
            }
            "newmtl" => {
                if rest.is_empty() {
                    return Err(IoError::at(path, ln, "newmtl without a name"));
                }
                continue;
            }
            _ => continue,
        };
        if rest.len() < need {
            return Err(IoError::at(
                path,
                ln,
                format!("{kw} needs {need} number(s), found {}", rest.len()),
            ));
        }
        for w in &rest[..need] {
            match parse_f32(w) {
                Some(x) if x.is_finite() => {}
                _ => return Err(IoError::at(path, ln, format!("{kw}: bad number `{w}`"))),
            }
        }
    }
    Ok(())
}

/// Our material from tobj's: absent fields take [`Material::default`]'s values, and an
/// absent `Ka` is the material's `Kd` (as every model of ../shared/models writes it, and as
/// `Material::default` has it).
fn convert_material(m: &tobj::Material) -> Material {
    let d = Material::default();
    let v = |a: Option<[f32; 3]>, dflt: Vec3| a.map_or(dflt, Vec3::from);
    let tr = m
        .unknown_param
        .get("Tr")
        .and_then(|s| s.trim().parse::<f32>().ok());
    let kd = v(m.diffuse, d.kd);
    Material {
        name: m.name.clone(),
        ka: v(m.ambient, kd),
        kd,
        ks: v(m.specular, Vec3::ZERO),
        ns: m.shininess.unwrap_or(d.ns),
        ke: v(m.emissive, Vec3::ZERO),
        ni: m.optical_density.unwrap_or(1.0),
        dissolve: m.dissolve.or(tr.map(|t| 1.0 - t)).unwrap_or(1.0),
        illum: m.illumination_model.unwrap_or(d.illum),
    }
}

/// Statistics of one loaded OBJ file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ObjStats {
    /// Faces (f records).
    pub faces: usize,
    /// Vertices (v records).
    pub vertices: usize,
    /// The MTL files it used.
    pub mtl_files: Vec<PathBuf>,
}

/// Loads the OBJ at `path` (and its MTL files) into `builder`, numbering its faces after
/// those already there.
///
/// # Errors
/// The operating system's kind when the OBJ or an MTL file cannot be read,
/// [`IoErrorKind::Syntax`] with the file and line for a malformed record,
/// [`IoErrorKind::Invalid`] for an inconsistency (an index out of range, a face count that
/// does not match).
pub fn load_obj(
    source: &dyn Source,
    path: &Path,
    builder: &mut SceneBuilder,
) -> Result<ObjStats, IoError> {
    let text = read_text(source, path)?;
    let scan = scan_obj(path, &text)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    // Materials: every mtllib, in order; names resolve to the first definition.
    let mut materials: Vec<tobj::Material> = Vec::new();
    let mut by_name: HashMap<String, usize> = HashMap::new();
    let mut mtl_files = Vec::new();
    for (ln, lib) in &scan.mtllibs {
        let mpath = dir.join(lib);
        let mtext = read_text(source, &mpath).map_err(|e| IoError {
            message: format!("{} (mtllib on line {ln} of {})", e.message, path.display()),
            ..e
        })?;
        scan_mtl(&mpath, &mtext)?;
        let (mats, _) = tobj::load_mtl_buf(&mut BufReader::new(mtext.as_bytes())).map_err(|e| {
            IoError::file(&mpath, format!("MTL error: {e}")).with_kind(IoErrorKind::Syntax)
        })?;
        for m in mats {
            by_name.entry(m.name.clone()).or_insert(materials.len());
            materials.push(m);
        }
        mtl_files.push(mpath);
    }
    for (ln, name) in &scan.usemtl {
        if !by_name.contains_key(name) {
            return Err(IoError::at(
                path,
                *ln,
                format!("usemtl `{name}`: no such material in the MTL files"),
            ));
        }
    }
    // Geometry through tobj; materials are ours (each MTL file parsed once, above), so
    // tobj gets none and every face takes the material of the last `usemtl` before it.
    let opts = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj_buf(&mut BufReader::new(text.as_bytes()), &opts, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| IoError::file(path, format!("OBJ error: {e}")).with_kind(IoErrorKind::Syntax))?;
    // Only the first definition of each name is a material of the scene.
    let mut local: Vec<u32> = vec![u32::MAX; materials.len()];
    for (i, m) in materials.iter().enumerate() {
        if by_name[&m.name] == i {
            local[i] = builder.material(convert_material(m));
        }
    }
    let mut default_mat: Option<u32> = None;
    let mut next_usemtl = 0usize;
    let mut current: Option<u32> = None;
    let mut face = 0usize;
    for model in &models {
        let mesh = &model.mesh;
        builder.object(model.name.clone());
        let base: Vec<u32> = mesh
            .positions
            .chunks_exact(3)
            .map(|p| builder.position(Vec3::new(p[0], p[1], p[2])))
            .collect();
        let arities: Vec<u32> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.clone()
        };
        let mut start = 0usize;
        for &n in &arities {
            let idx = &mesh.indices[start..start + n as usize];
            start += n as usize;
            // Cross-check against the scan: same face, same positions.
            let Some((ln, want, normal_idx)) = scan.faces.get(face) else {
                return Err(IoError::file(
                    path,
                    "tobj returned more faces than the file has `f` records",
                ));
            };
            let ok = idx.len() == want.len()
                && idx.iter().zip(want).all(|(&i, &w)| {
                    let p = &mesh.positions[3 * i as usize..3 * i as usize + 3];
                    Vec3::new(p[0], p[1], p[2]).to_array().map(f32::to_bits)
                        == scan.positions[w].to_array().map(f32::to_bits)
                });
            if !ok {
                return Err(IoError::at(
                    path,
                    *ln,
                    "face does not match what tobj loaded (unsupported OBJ construct)",
                ));
            }
            while next_usemtl < scan.usemtl.len() && scan.usemtl[next_usemtl].0 < *ln {
                current = Some(local[by_name[&scan.usemtl[next_usemtl].1]]);
                next_usemtl += 1;
            }
            let mat = match current {
                Some(m) => m,
                None => *default_mat.get_or_insert_with(|| builder.material(Material::default())),
            };
            let verts: Vec<u32> = idx.iter().map(|&i| base[i as usize]).collect();
            match normal_idx {
                Some(ni) => {
                    let normals: Vec<Vec3> = ni.iter().map(|&i| scan.normals[i]).collect();
                    builder.face_with_normals(&verts, &normals, mat)
                }
                None => builder.face(&verts, mat),
            };
            face += 1;
        }
    }
    if face != scan.faces.len() {
        return Err(IoError::file(
            path,
            format!(
                "tobj returned {face} faces, the file has {} `f` records",
                scan.faces.len()
            ),
        ));
    }
    Ok(ObjStats {
        faces: face,
        vertices: scan.positions.len(),
        mtl_files,
    })
}

/// The OBJ and MTL text of `scene` (positions, faces in id order with their materials and
/// objects, every material; not OBJ corner normals), so that [`load_obj`] gives its faces,
/// materials and objects back: positions print in
/// Rust's shortest form that parses back to the same `f32`, faces keep their vertex order,
/// each face names its material (`usemtl` where it changes), objects become `o` records.
/// `mtl_name` is the MTL file the OBJ names in `mtllib`. Material names must be unique
/// (the first definition wins on loading) and must not hold whitespace.
#[must_use]
pub fn obj_text(scene: &raster_core::Scene, mtl_name: &str) -> (String, String) {
    use std::fmt::Write as _;
    let mut obj = format!("# written by raster-io\nmtllib {mtl_name}\n");
    for p in scene.positions() {
        let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
    }
    let objects = scene.objects();
    let mut current: Option<u32> = None;
    for f in 0..scene.face_count() as u32 {
        if let Some(o) = objects
            .iter()
            .find(|o| o.first_face == f && o.face_count > 0)
        {
            let _ = writeln!(obj, "o {}", o.name);
            current = None;
        }
        let m = scene.faces()[f as usize].material;
        if current != Some(m) {
            let _ = writeln!(obj, "usemtl {}", scene.materials()[m as usize].name);
            current = Some(m);
        }
        obj.push('f');
        for &v in scene.face_vertices(f) {
            let _ = write!(obj, " {}", v + 1);
        }
        obj.push('\n');
    }
    let mut mtl = String::from("# written by raster-io\n");
    for m in scene.materials() {
        let v = |k: &str, c: Vec3| format!("{k} {} {} {}\n", c.x, c.y, c.z);
        let _ = write!(
            mtl,
            "\nnewmtl {}\n{}{}{}{}Ns {}\nNi {}\nd {}\nillum {}\n",
            m.name,
            v("Ka", m.ka),
            v("Kd", m.kd),
            v("Ks", m.ks),
            v("Ke", m.ke),
            m.ns,
            m.ni,
            m.dissolve,
            m.illum
        );
    }
    (obj, mtl)
}

/// Writes `scene` as `obj_path` and, beside it, the MTL file of the same stem
/// ([`obj_text`]); each file is written whole or not at all.
///
/// # Errors
/// As [`crate::write_atomic`], for either file.
pub fn write_obj(obj_path: &Path, scene: &raster_core::Scene) -> Result<(), IoError> {
    let mtl_path = obj_path.with_extension("mtl");
    let mtl_name = mtl_path
        .file_name()
        .map_or_else(|| "scene.mtl".into(), |n| n.to_string_lossy().into_owned());
    let (obj, mtl) = obj_text(scene, &mtl_name);
    crate::images::write_atomic(&mtl_path, mtl.as_bytes())?;
    crate::images::write_atomic(obj_path, obj.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Memory;

    #[test]
    fn written_obj_loads_back_to_the_same_scene() {
        let mut b = SceneBuilder::new();
        let m0 = b.material(Material {
            name: "glass".into(),
            ks: Vec3::new(0.1, 0.2, 0.3),
            ke: Vec3::new(1e-7, 0.0, 3.5),
            ni: 1.45,
            dissolve: 0.125,
            illum: 7,
            ns: 123.5,
            ..Material::default()
        });
        let m1 = b.material(Material {
            name: "matte".into(),
            ..Material::default()
        });
        let p: Vec<u32> = [
            [0.1f32, 0.0, 0.0],
            [1.0 / 3.0, 0.0, 0.0],
            [0.0, 1e-30, 0.0],
            [7.0, 8.0, 3e30],
        ]
        .iter()
        .map(|&c| b.position(Vec3::from(c)))
        .collect();
        b.object("a");
        b.face(&[p[0], p[1], p[2]], m0);
        b.face(&[p[0], p[2], p[3], p[1]], m1);
        b.object("b");
        b.face(&[p[3], p[2], p[1]], m1);
        let scene = b.build().unwrap();
        let (obj, mtl) = obj_text(&scene, "m.mtl");
        let back = load(&obj, &mtl).unwrap();
        assert_eq!(back.positions(), scene.positions());
        assert_eq!(back.faces(), scene.faces());
        assert_eq!(back.materials(), scene.materials());
        assert_eq!(back.objects(), scene.objects());
    }

    fn load(obj: &str, mtl: &str) -> Result<raster_core::Scene, IoError> {
        let src = Memory::new().with("m.obj", obj).with("m.mtl", mtl);
        let mut b = SceneBuilder::new();
        load_obj(&src, Path::new("m.obj"), &mut b)?;
        b.build()
            .map_err(|e| IoError::file(Path::new("m.obj"), e.to_string()))
    }

    #[test]
    fn faces_keep_file_order_across_objects() {
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\no a\nusemtl red\nf 1 2 3\no b\nusemtl blue\nf 2 4 3\nf 1 2 4 3\n";
        let mtl = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nTr 0.25\n";
        let s = load(obj, mtl).unwrap();
        assert_eq!(s.face_count(), 3);
        assert_eq!(s.face_material(0).kd, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(s.face_material(1).kd, Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(s.face_material(1).dissolve, 0.75);
        assert_eq!(s.face_vertices(2).len(), 4);
        // Welded: 4 distinct positions although tobj copies them per object.
        assert_eq!(s.positions().len(), 4);
    }

    #[test]
    fn normals_materials_and_their_defaults() {
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 1 0\nusemtl twice\nf 1//1 2//1 3//2\nusemtl plain\nf 1 2 3\nf 1//1 2 3//1\n";
        let mtl =
            "newmtl twice\nKd 0.1 0.2 0.3\nnewmtl plain\nKd 0.5 0.5 0.5\nnewmtl twice\nKd 1 1 1\n";
        let s = load(obj, mtl).unwrap();
        // vn kept per corner, normalised.
        assert_eq!(s.obj_normals(0).unwrap(), &[Vec3::Z, Vec3::Z, Vec3::Y]);
        // No vn, or only some corners: none.
        assert!(s.obj_normals(1).is_none() && s.obj_normals(2).is_none());
        // The first definition of a repeated name wins; absent Ka is Kd.
        let m = s.face_material(0);
        assert_eq!(m.kd, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(m.ka, m.kd);
        assert_eq!(s.face_material(1).kd, Vec3::splat(0.5));
        assert_eq!(
            raster_core::Material::default().ka,
            raster_core::Material::default().kd
        );
    }
}
