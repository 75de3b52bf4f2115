//! The plain mesh of a scene: welded positions, polygonal faces with global ids and their
//! materials and objects, OBJ normals per corner, and the one triangulation every method
//! shares.
//!
//! Positions are welded exactly by the builder (bit-identical f32 coordinates share one
//! index); every polygon keeps the global id of the OBJ `f` record it came from; the
//! triangulation ([`crate::geom::triangulate`]: fan where valid, ear clipping otherwise) is
//! computed once, O(n) per face of n vertices. The analyses of the scene layer (topology,
//! properties, intersections, convexity, normals) take a [`Mesh`], never the lit scene.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::geom::polygon::{Polygon, is_convex};
use crate::geom::predicates::Side;
use crate::geom::triangulate::{TriangulationKind, triangulate_polygon};
use crate::ray::TriangleSet;

/// Face id of "no face": the visible set holds it where no face is hit.
pub const BACKGROUND: u32 = 0xFFFF_FFFF;

/// A material, with the MTL fields of CONVENTIONS.md.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Material name (the `newmtl` name).
    pub name: String,
    /// Ambient reflectance `Ka`.
    pub ka: Vec3,
    /// Diffuse reflectance `Kd`.
    pub kd: Vec3,
    /// Specular reflectance `Ks`.
    pub ks: Vec3,
    /// Specular exponent `Ns`.
    pub ns: f32,
    /// Emission `Ke` (emissive faces are area lights).
    pub ke: Vec3,
    /// Index of refraction `Ni`.
    pub ni: f32,
    /// Opacity `d` (1 - `Tr`): 1 is opaque.
    pub dissolve: f32,
    /// Illumination model `illum`.
    pub illum: u8,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".to_owned(),
            ka: Vec3::splat(0.8),
            kd: Vec3::splat(0.8),
            ks: Vec3::ZERO,
            ns: 1.0,
            ke: Vec3::ZERO,
            ni: 1.0,
            dissolve: 1.0,
            illum: 1,
        }
    }
}

impl Material {
    /// True when the specular term is not zero.
    #[must_use]
    pub fn is_specular(&self) -> bool {
        self.ks.max_element() > 0.0 && self.illum >= 2
    }
    /// True when light passes through (`d` < 1 or a refractive `illum`).
    #[must_use]
    pub fn is_transmissive(&self) -> bool {
        self.dissolve < 1.0 || matches!(self.illum, 4 | 6 | 7 | 9)
    }
    /// True for mirror-like `illum` models (3 and up).
    #[must_use]
    pub fn is_reflective(&self) -> bool {
        self.illum >= 3 && self.ks.max_element() > 0.0
    }
    /// True when the material emits light.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        self.ke.max_element() > 0.0
    }
}

/// One polygon of the scene: an OBJ `f` record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Face {
    /// Offset of its first vertex index in the scene's index list (see
    /// [`Mesh::face_vertices`]).
    pub start: u32,
    /// Number of vertices (3 or more).
    pub len: u32,
    /// Index into [`Mesh::materials`].
    pub material: u32,
    /// Index into [`Mesh::objects`].
    pub object: u32,
}

/// A named group of consecutive faces (an OBJ `o`/`g`, as tobj returns models).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Object {
    /// Name of the object.
    pub name: String,
    /// First face id of the object.
    pub first_face: u32,
    /// Number of faces.
    pub face_count: u32,
}

/// The geometry of a scene: welded positions, faces, materials, objects, corner normals and
/// the shared triangulation. Face ids are indices into [`Mesh::faces`].
#[derive(Debug, Clone)]
pub struct Mesh {
    positions: Vec<Vec3>,
    face_indices: Vec<u32>,
    faces: Vec<Face>,
    materials: Vec<Material>,
    objects: Vec<Object>,
    // OBJ normals per face corner (parallel to face_indices), zero where none; empty when
    // the scene has none at all.
    corner_normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    triangle_face: Vec<u32>,
    triangle_corners: Vec<[u32; 3]>,
    concave_faces: usize,
    // Faces triangulated as given (a sectioned face keeps its original triangles' pieces):
    // face id -> triangles of corner positions in the face.
    given_triangles: HashMap<u32, Vec<[u32; 3]>>,
}

impl Mesh {
    /// The mesh of validated parts (the builder's), triangulated.
    pub(super) fn new(
        positions: Vec<Vec3>,
        face_indices: Vec<u32>,
        faces: Vec<Face>,
        materials: Vec<Material>,
        objects: Vec<Object>,
        corner_normals: Vec<Vec3>,
        given_triangles: HashMap<u32, Vec<[u32; 3]>>,
    ) -> Self {
        let mut mesh = Mesh {
            given_triangles,
            positions,
            face_indices,
            faces,
            materials,
            objects,
            corner_normals,
            triangles: Vec::new(),
            triangle_face: Vec::new(),
            triangle_corners: Vec::new(),
            concave_faces: 0,
        };
        mesh.triangulate();
        mesh
    }

    fn triangulate(&mut self) {
        let mut tris = Vec::with_capacity(self.faces.len());
        let mut tf = Vec::with_capacity(self.faces.len());
        let mut corners = Vec::with_capacity(self.faces.len());
        let mut concave = 0;
        let mut poly = Vec::new();
        for (id, f) in self.faces.iter().enumerate() {
            let idx = &self.face_indices[f.start as usize..(f.start + f.len) as usize];
            if let Some(given) = self.given_triangles.get(&(id as u32)) {
                for t in given {
                    tris.push(t.map(|k| idx[k as usize]));
                    tf.push(id as u32);
                    corners.push(t.map(|k| f.start + k));
                }
                continue;
            }
            poly.clear();
            poly.extend(idx.iter().map(|&i| self.positions[i as usize]));
            let kind = triangulate_polygon(&poly, |a, b, c| {
                tris.push([idx[a], idx[b], idx[c]]);
                tf.push(id as u32);
                corners.push([a, b, c].map(|k| f.start + k as u32));
            });
            if kind == TriangulationKind::EarClip {
                concave += 1;
            }
        }
        self.triangles = tris;
        self.triangle_face = tf;
        self.triangle_corners = corners;
        self.concave_faces = concave;
    }

    /// Welded positions (f32, as loaded).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// All faces; a face's id is its index.
    #[must_use]
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }
    /// Number of faces.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }
    /// The welded vertex indices of face `id`, in the order of the file.
    #[must_use]
    pub fn face_vertices(&self, id: u32) -> &[u32] {
        let f = &self.faces[id as usize];
        &self.face_indices[f.start as usize..(f.start + f.len) as usize]
    }
    /// Materials (at least one).
    #[must_use]
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }
    /// The material of face `id`.
    #[must_use]
    pub fn face_material(&self, id: u32) -> &Material {
        &self.materials[self.faces[id as usize].material as usize]
    }
    /// Objects in file order.
    #[must_use]
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }
    /// The shared triangulation: welded vertex indices of each triangle.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Face id of each triangle of [`Mesh::triangles`].
    #[must_use]
    pub fn triangle_faces(&self) -> &[u32] {
        &self.triangle_face
    }
    /// The face corners each triangle of [`Mesh::triangles`] uses: indices into the corner
    /// arrays (corner `i` of face `f` is `faces()[f].start + i`), in the triangle's vertex
    /// order, for per-corner attributes such as normals.
    #[must_use]
    pub fn triangle_corners(&self) -> &[[u32; 3]] {
        &self.triangle_corners
    }
    /// The triangles face `id` was given ([`crate::SceneBuilder::face_with_triangles`]), as
    /// corner positions in the face, or None when the mesh triangulated it.
    #[must_use]
    pub fn given_triangles(&self, id: u32) -> Option<&[[u32; 3]]> {
        self.given_triangles.get(&id).map(Vec::as_slice)
    }
    /// Number of faces that were ear-clipped because a fan would not cover them.
    #[must_use]
    pub fn concave_face_count(&self) -> usize {
        self.concave_faces
    }
    /// The OBJ normals (`vn`) of face `id`'s corners, unit length (zero where a given normal
    /// was zero), or None when the file gave none for it.
    #[must_use]
    pub fn obj_normals(&self, id: u32) -> Option<&[Vec3]> {
        if self.corner_normals.is_empty() {
            return None;
        }
        let f = &self.faces[id as usize];
        let n = &self.corner_normals[f.start as usize..(f.start + f.len) as usize];
        (!n.iter().all(|v| *v == Vec3::ZERO)).then_some(n)
    }
    /// True when some face has OBJ normals.
    #[must_use]
    pub fn has_obj_normals(&self) -> bool {
        self.corner_normals.iter().any(|v| *v != Vec3::ZERO)
    }
    /// Axis-aligned bounds `(min, max)` of the positions used by faces.
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for &i in &self.face_indices {
            let p = self.positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
        (lo, hi)
    }
    /// Position `i` widened to f64 (exactly): the one f32-to-f64 step of every exact
    /// computation on the mesh.
    #[must_use]
    #[inline]
    pub fn position(&self, i: u32) -> DVec3 {
        self.positions[i as usize].as_dvec3()
    }
    /// The f64 vertices of face `f`, in the order of the file.
    #[must_use]
    pub fn face_points(&self, f: u32) -> Vec<DVec3> {
        self.face_vertices(f)
            .iter()
            .map(|&i| self.position(i))
            .collect()
    }

    /// The world-space polygon of face `face`, as in the scene.
    #[must_use]
    pub fn face_polygon(&self, face: u32) -> Polygon {
        Polygon {
            face,
            split: false,
            points: self
                .face_vertices(face)
                .iter()
                .map(|&i| self.position(i))
                .collect(),
        }
    }

    /// The scene's polygons in world space, for methods that order them once for many views
    /// (BSP trees, octrees, clusters): each face whole where it is convex and exactly planar
    /// (every vertex on its anchor's plane, by the exact predicate: then its depths are its
    /// triangles' in every view), its triangles of the shared triangulation otherwise; in face
    /// order. Zero-area faces and triangles are left out.
    #[must_use]
    pub fn polygons(&self) -> Vec<Polygon> {
        let tf = self.triangle_faces();
        let mut out = Vec::with_capacity(self.face_count());
        let mut t = 0usize;
        for face in 0..self.face_count() as u32 {
            let start = t;
            while t < tf.len() && tf[t] == face {
                t += 1;
            }
            let poly = self.face_polygon(face);
            if let Some(plane) = poly.plane()
                && poly.points.iter().all(|&p| plane.side(p) == Side::On)
                && is_convex(&poly.points, plane.normal)
            {
                out.push(poly);
                continue;
            }
            for tri in start..t {
                let p = Polygon {
                    face,
                    split: false,
                    points: self.triangles()[tri]
                        .iter()
                        .map(|&i| self.position(i))
                        .collect(),
                };
                if p.plane().is_some() {
                    out.push(p);
                }
            }
        }
        out
    }
}

impl TriangleSet {
    /// The triangles of a scene's shared triangulation, in world space (f32 positions
    /// widened to f64, exactly), in scene triangle order.
    #[must_use]
    pub fn of_scene(scene: &Mesh) -> Self {
        Self {
            vertices: scene
                .triangles()
                .iter()
                .map(|t| t.map(|i| scene.position(i)))
                .collect(),
            faces: scene.triangle_faces().to_vec(),
        }
    }
}
