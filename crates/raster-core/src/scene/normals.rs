//! Face and vertex normals on welded positions: the inputs of Gouraud and Phong shading.
//!
//! Face normals are Newell normals (exact for planar polygons, the best plane's normal for
//! the rest), normalised, in f64. Vertex normals are computed per face corner from the
//! normals of the faces around its welded vertex (DESIGN.md: welded, so normals do not break
//! where tobj duplicated vertices), weighted three ways: plain average (Gouraud 1971, the
//! seed's rule), by face area (Max 1999 discusses both), or by the face's angle at the vertex
//! (Thürmer and Wüthrich 1998, independent of how the faces around a vertex are tessellated).
//! With a crease angle, a corner averages only the faces whose normals lie within that angle
//! of its own face's normal, so hard edges stay hard. OBJ `vn` normals are kept per corner
//! by the scene ([`Mesh::obj_normals`]). Cost O(sum of vertex degrees squared) with a
//! crease angle, O(corners) without. Degenerate input: faces with a zero normal give no
//! weight; a corner whose sum cancels to zero gets its face's normal (or zero when that is
//! zero too).

use glam::{DVec3, Vec3};

use crate::geom::triangulate::newell_normal;
use crate::scene::mesh::Mesh;

/// Unit world-space normal of every face (Newell's normal; zero for degenerate faces).
#[must_use]
pub fn face_normals(scene: &Mesh) -> Vec<DVec3> {
    (0..scene.face_count() as u32)
        .map(|f| newell_normal(&scene.face_points(f)).normalize_or_zero())
        .collect()
}

/// How the normals of the faces around a vertex are weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum NormalWeighting {
    /// Every face counts once (Gouraud 1971).
    Average,
    /// By face area.
    Area,
    /// By the face's interior angle at the vertex (Thürmer and Wüthrich 1998).
    #[default]
    Angle,
}

/// Where the normals for shading come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum NormalSource {
    /// One normal per face (flat).
    #[default]
    Face,
    /// Vertex normals, weighted.
    Vertex(NormalWeighting),
    /// The OBJ file's `vn` normals; faces without them use their face normal.
    Obj,
}

/// One normal per face corner, indexed like the scene's corners: corner `i` of face `f` is
/// entry `scene.faces()[f].start + i`.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerNormals {
    normals: Vec<Vec3>,
}

impl CornerNormals {
    /// Computes the corner normals of `scene` from `source`; with `crease_deg`, vertex
    /// normals average only faces within that angle of the corner's own face.
    #[must_use]
    pub fn compute(scene: &Mesh, source: NormalSource, crease_deg: Option<f64>) -> Self {
        let faces = face_normals(scene);
        let corners: usize = scene.faces().iter().map(|f| f.len as usize).sum();
        let mut normals = vec![Vec3::ZERO; corners];
        match source {
            NormalSource::Face => {
                for (f, face) in scene.faces().iter().enumerate() {
                    for i in 0..face.len as usize {
                        normals[face.start as usize + i] = faces[f].as_vec3();
                    }
                }
            }
            NormalSource::Obj => {
                for (f, face) in scene.faces().iter().enumerate() {
                    let obj = scene.obj_normals(f as u32);
                    for i in 0..face.len as usize {
                        let n = obj.map_or(Vec3::ZERO, |n| n[i]);
                        normals[face.start as usize + i] = if n == Vec3::ZERO {
                            faces[f].as_vec3()
                        } else {
                            n
                        };
                    }
                }
            }
            NormalSource::Vertex(w) => vertex_normals(scene, &faces, w, crease_deg, &mut normals),
        }
        Self { normals }
    }

    /// All corner normals.
    #[must_use]
    pub fn as_slice(&self) -> &[Vec3] {
        &self.normals
    }

    /// The normals of face `f`'s corners.
    #[must_use]
    pub fn face(&self, scene: &Mesh, f: u32) -> &[Vec3] {
        let face = &scene.faces()[f as usize];
        &self.normals[face.start as usize..(face.start + face.len) as usize]
    }

    /// The normals at the three corners of scene triangle `t` (the corners of its face that
    /// it uses, [`Mesh::triangle_corners`]).
    #[must_use]
    pub fn triangle(&self, scene: &Mesh, t: u32) -> [Vec3; 3] {
        scene.triangle_corners()[t as usize].map(|c| self.normals[c as usize])
    }
}

fn vertex_normals(
    scene: &Mesh,
    faces: &[DVec3],
    weighting: NormalWeighting,
    crease_deg: Option<f64>,
    out: &mut [Vec3],
) {
    // Per corner: its face's weighted normal.
    let mut weighted = vec![DVec3::ZERO; out.len()];
    for (f, face) in scene.faces().iter().enumerate() {
        let p = scene.face_points(f as u32);
        let area = newell_normal(&p).length() / 2.0;
        for i in 0..p.len() {
            let w = match weighting {
                NormalWeighting::Average => 1.0,
                NormalWeighting::Area => area,
                NormalWeighting::Angle => {
                    let prev = p[(i + p.len() - 1) % p.len()] - p[i];
                    let next = p[(i + 1) % p.len()] - p[i];
                    if prev == DVec3::ZERO || next == DVec3::ZERO {
                        0.0
                    } else {
                        prev.angle_between(next)
                    }
                }
            };
            weighted[face.start as usize + i] = faces[f] * w;
        }
    }
    // Corners around each welded vertex (CSR).
    let nv = scene.positions().len();
    let mut start = vec![0u32; nv + 1];
    let mut corner_face = vec![0u32; out.len()];
    for (f, face) in scene.faces().iter().enumerate() {
        for (i, &v) in scene.face_vertices(f as u32).iter().enumerate() {
            start[v as usize + 1] += 1;
            corner_face[face.start as usize + i] = f as u32;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut around = vec![0u32; out.len()];
    for (f, face) in scene.faces().iter().enumerate() {
        for (i, &v) in scene.face_vertices(f as u32).iter().enumerate() {
            around[fill[v as usize] as usize] = face.start + i as u32;
            fill[v as usize] += 1;
        }
    }
    let cos_limit = crease_deg.map(|d| d.to_radians().cos());
    for v in 0..nv {
        let corners = &around[start[v] as usize..start[v + 1] as usize];
        let all: DVec3 = corners.iter().map(|&c| weighted[c as usize]).sum();
        for &c in corners {
            let own = faces[corner_face[c as usize] as usize];
            let sum = match cos_limit {
                None => all,
                Some(cos) => corners
                    .iter()
                    .filter(|&&d| {
                        let n = faces[corner_face[d as usize] as usize];
                        d == c || (own != DVec3::ZERO && n.dot(own) >= cos)
                    })
                    .map(|&d| weighted[d as usize])
                    .sum(),
            };
            let n = sum.normalize_or_zero();
            out[c as usize] = if n == DVec3::ZERO { own } else { n }.as_vec3();
        }
    }
}
