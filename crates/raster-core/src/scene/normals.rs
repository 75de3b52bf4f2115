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
//! by the scene ([`Scene::obj_normals`]). Cost O(sum of vertex degrees squared) with a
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
        .map(|f| newell_normal(&face_points(scene, f)).normalize_or_zero())
        .collect()
}

/// The f64 world-space vertices of face `f`.
pub(crate) fn face_points(scene: &Mesh, f: u32) -> Vec<DVec3> {
    scene
        .face_vertices(f)
        .iter()
        .map(|&i| scene.positions()[i as usize].as_dvec3())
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
    /// it uses, [`Scene::triangle_corners`]).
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
        let p = face_points(scene, f as u32);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builder::SceneBuilder;
    use crate::scene::world::Scene;

    /// An octahedron refined `k` times by midpoint subdivision, projected on the unit
    /// sphere (a "geodesic" sphere built here, so the test has no dependency).
    fn sphere(k: u32) -> Scene {
        let mut tris: Vec<[DVec3; 3]> = Vec::new();
        let a = [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
        ];
        for (i, j, l) in [
            (0, 1, 2),
            (1, 3, 2),
            (3, 4, 2),
            (4, 0, 2),
            (1, 0, 5),
            (3, 1, 5),
            (4, 3, 5),
            (0, 4, 5),
        ] {
            tris.push([a[i], a[j], a[l]]);
        }
        for _ in 0..k {
            tris = tris
                .iter()
                .flat_map(|t| {
                    let m = |p: DVec3, q: DVec3| ((p + q) / 2.0).normalize();
                    let (ab, bc, ca) = (m(t[0], t[1]), m(t[1], t[2]), m(t[2], t[0]));
                    [[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]
                })
                .collect();
        }
        let mut b = SceneBuilder::new();
        for t in &tris {
            let v = t.map(|p| b.position(p.as_vec3()));
            b.face(&v, 0);
        }
        b.build().unwrap()
    }

    fn max_error(scene: &Mesh, n: &CornerNormals) -> f64 {
        let mut worst = 0.0f64;
        for f in 0..scene.face_count() as u32 {
            for (i, &v) in scene.face_vertices(f).iter().enumerate() {
                let exact = scene.positions()[v as usize].as_dvec3().normalize();
                let got = n.face(scene, f)[i].as_dvec3();
                worst = worst.max(got.angle_between(exact));
            }
        }
        worst
    }

    #[test]
    fn vertex_normals_of_a_sphere_converge_to_the_analytic_ones() {
        for w in [
            NormalWeighting::Average,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            let errs: Vec<f64> = (2..=5)
                .map(|k| {
                    let s = sphere(k);
                    max_error(
                        &s,
                        &CornerNormals::compute(&s, NormalSource::Vertex(w), None),
                    )
                })
                .collect();
            for pair in errs.windows(2) {
                assert!(pair[1] < pair[0] * 0.75, "{w:?}: {errs:?}");
            }
            assert!(errs[3] < 0.02, "{w:?}: {errs:?}");
            // Face normals are off by half a facet's angle at the vertices.
            let s = sphere(5);
            let flat = max_error(&s, &CornerNormals::compute(&s, NormalSource::Face, None));
            assert!(flat > errs[3] * 2.0, "{flat} vs {}", errs[3]);
        }
    }

    #[test]
    fn crease_keeps_a_cube_hard_and_obj_normals_are_kept() {
        let mut b = SceneBuilder::new();
        let p: Vec<u32> = (0..8)
            .map(|i| {
                b.position(Vec3::new(
                    (i & 1) as f32,
                    ((i >> 1) & 1) as f32,
                    ((i >> 2) & 1) as f32,
                ))
            })
            .collect();
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            b.face(&q.map(|i| p[i]), 0);
        }
        let up = [Vec3::Y; 3];
        let tri = [
            b.position(Vec3::new(5.0, 0.0, 0.0)),
            b.position(Vec3::new(6.0, 0.0, 0.0)),
            b.position(Vec3::new(5.0, 0.0, 1.0)),
        ];
        b.face_with_normals(&tri, &up.map(|v| v * 2.0), 0);
        let s = b.build().unwrap();
        let faces = face_normals(&s);
        let creased =
            CornerNormals::compute(&s, NormalSource::Vertex(NormalWeighting::Angle), Some(30.0));
        for f in 0..6 {
            for n in creased.face(&s, f) {
                assert!((n.as_dvec3() - faces[f as usize]).length() < 1e-6);
            }
        }
        let smooth = CornerNormals::compute(&s, NormalSource::Vertex(NormalWeighting::Angle), None);
        let c = smooth.face(&s, 0)[0].as_dvec3();
        assert!((c - DVec3::splat(-1.0).normalize()).length() < 1e-6, "{c}");
        // OBJ normals: kept (normalised) where given, face normals elsewhere.
        let obj = CornerNormals::compute(&s, NormalSource::Obj, None);
        assert_eq!(obj.face(&s, 6), &[Vec3::Y; 3]);
        assert!((obj.face(&s, 0)[0].as_dvec3() - faces[0]).length() < 1e-6);
        assert!(s.obj_normals(0).is_none() && s.obj_normals(6).is_some());
    }
}
