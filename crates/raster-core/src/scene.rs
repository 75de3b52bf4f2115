//! The scene model: welded positions, polygonal faces with global ids, materials, lights.
//!
//! A [`Scene`] is built once from validated values ([`SceneBuilder`]) and never changes:
//! positions are welded exactly (bit-identical f32 coordinates share one index), every
//! polygon keeps the global id of the OBJ `f` record it came from, and the triangulation
//! every method shares is computed here, once (see [`crate::triangulate`]).

use std::collections::HashMap;
use std::sync::OnceLock;

use glam::Vec3;

use crate::topology::EdgeList;
use crate::traits::{Intersections, SceneTraits};
use crate::triangulate::{TriangulationKind, triangulate_polygon};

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

/// A light source of the local illumination model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// A point light at `position` with attenuation `f_att = min(1, 1 / (c1 + c2 d + c3 d^2))`.
    Point {
        /// World position.
        position: Vec3,
        /// `I_p` per channel.
        intensity: Vec3,
        /// `(c1, c2, c3)`.
        attenuation: Vec3,
    },
    /// A light at infinity; `direction` is the way the light travels.
    Directional {
        /// Direction of travel (need not be normalised).
        direction: Vec3,
        /// `I_p` per channel.
        intensity: Vec3,
    },
}

/// A boolean operation on two closed objects (constructive solid geometry).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CsgOp {
    /// Inside either.
    Union,
    /// Inside both.
    Intersection,
    /// Inside the first, outside the second.
    Difference,
}

impl CsgOp {
    /// The result for a point inside `a` and/or `b`.
    #[must_use]
    #[inline]
    pub fn apply(self, a: bool, b: bool) -> bool {
        match self {
            CsgOp::Union => a || b,
            CsgOp::Intersection => a && b,
            CsgOp::Difference => a && !b,
        }
    }
}

/// A boolean operation of the scene: `a op b` of two of its objects (indices into
/// [`Scene::objects`]); the other objects are drawn as they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Csg {
    /// The operation.
    pub op: CsgOp,
    /// First operand.
    pub a: u32,
    /// Second operand.
    pub b: u32,
}

/// One polygon of the scene: an OBJ `f` record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Face {
    /// Offset of its first vertex index in the scene's index list (see
    /// [`Scene::face_vertices`]).
    pub start: u32,
    /// Number of vertices (3 or more).
    pub len: u32,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Index into [`Scene::objects`].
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

/// Errors from building a scene out of raw values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The scene has no face.
    #[error("the scene has no faces")]
    Empty,
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} has a non-finite coordinate {value:?}")]
    NonFinite {
        /// Index of the position as given to the builder.
        index: usize,
        /// The offending position.
        value: [f32; 3],
    },
    /// A face refers to a position that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {count} vertices")]
    BadIndex {
        /// Face id.
        face: usize,
        /// The bad index.
        index: u32,
        /// Number of positions.
        count: usize,
    },
    /// A face has fewer than three vertices.
    #[error("face {face} has {len} vertices; a face needs at least 3")]
    TooFewVertices {
        /// Face id.
        face: usize,
        /// Its vertex count.
        len: usize,
    },
    /// A face's corner normals do not match its vertices, or one is not finite.
    #[error(
        "face {face} has {normals} corner normals for {vertices} vertices, or a non-finite one"
    )]
    BadNormals {
        /// Face id.
        face: usize,
        /// Number of normals given.
        normals: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// A face refers to a material that does not exist.
    #[error("face {face} refers to material {material}, but there are only {count}")]
    BadMaterial {
        /// Face id.
        face: usize,
        /// The bad material index.
        material: u32,
        /// Number of materials.
        count: usize,
    },
    /// A boolean operation names objects that do not exist, or one object twice.
    #[error("csg: objects {a} and {b} must be two different objects of the {count}")]
    BadCsg {
        /// First operand.
        a: u32,
        /// Second operand.
        b: u32,
        /// Number of objects.
        count: usize,
    },
    /// Too many faces or vertices for 32-bit ids.
    #[error("too many faces or vertices for 32-bit ids")]
    TooLarge,
}

/// Collects positions, faces and materials, then validates and welds them into a [`Scene`].
#[derive(Debug, Default, Clone)]
pub struct SceneBuilder {
    positions: Vec<Vec3>,
    faces: Vec<(Vec<u32>, u32, u32)>,
    // Per face: its OBJ `vn` normals, one per corner, where the file gave them.
    normals: Vec<Option<Vec<Vec3>>>,
    materials: Vec<Material>,
    objects: Vec<Object>,
    lights: Vec<Light>,
    ambient: Vec3,
    csg: Option<Csg>,
}

impl SceneBuilder {
    /// An empty builder.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds a position; returns its index for [`SceneBuilder::face`].
    pub fn position(&mut self, p: Vec3) -> u32 {
        self.positions.push(p);
        (self.positions.len() - 1) as u32
    }
    /// Adds a material; returns its index.
    pub fn material(&mut self, m: Material) -> u32 {
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }
    /// Starts a new object; the faces added after this belong to it.
    pub fn object(&mut self, name: impl Into<String>) {
        self.objects.push(Object {
            name: name.into(),
            first_face: self.faces.len() as u32,
            face_count: 0,
        });
    }
    /// Adds a face (its id is the number of faces added before it).
    ///
    /// # Panics
    /// Never: a face added before any object starts the default object.
    pub fn face(&mut self, vertices: &[u32], material: u32) -> u32 {
        if self.objects.is_empty() {
            self.object("default");
        }
        let obj = self.objects.len() as u32 - 1;
        self.objects.last_mut().expect("object exists").face_count += 1;
        self.faces.push((vertices.to_vec(), material, obj));
        self.normals.push(None);
        (self.faces.len() - 1) as u32
    }
    /// Adds a face with a normal per corner (OBJ `vn`, as given: they are normalised when
    /// the scene is built; zero ones stay zero and mean "none").
    pub fn face_with_normals(&mut self, vertices: &[u32], normals: &[Vec3], material: u32) -> u32 {
        let id = self.face(vertices, material);
        self.normals[id as usize] = Some(normals.to_vec());
        id
    }
    /// Adds a light.
    pub fn light(&mut self, l: Light) {
        self.lights.push(l);
    }
    /// Sets the ambient intensity `I_a`.
    pub fn ambient(&mut self, a: Vec3) {
        self.ambient = a;
    }
    /// Number of faces added so far.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }
    /// The objects started so far.
    #[must_use]
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }
    /// Sets the scene's boolean operation.
    pub fn csg(&mut self, csg: Csg) {
        self.csg = Some(csg);
    }

    /// Validates, welds positions exactly and triangulates every face.
    ///
    /// # Errors
    /// [`SceneError`]: no faces, a non-finite coordinate, a face with fewer than 3 vertices or
    /// an index, normal or material out of range, or a CSG pair that is not two different
    /// objects.
    pub fn build(self) -> Result<Scene, SceneError> {
        if self.faces.is_empty() {
            return Err(SceneError::Empty);
        }
        if self.faces.len() >= BACKGROUND as usize || self.positions.len() >= u32::MAX as usize {
            return Err(SceneError::TooLarge);
        }
        if let Some(c) = self.csg {
            let count = self.objects.len();
            if c.a == c.b || c.a as usize >= count || c.b as usize >= count {
                return Err(SceneError::BadCsg {
                    a: c.a,
                    b: c.b,
                    count,
                });
            }
        }
        let mut materials = self.materials;
        if materials.is_empty() {
            materials.push(Material::default());
        }
        // Validate positions and weld bit-identical ones.
        let mut weld: HashMap<[u32; 3], u32> = HashMap::with_capacity(self.positions.len());
        let mut remap = Vec::with_capacity(self.positions.len());
        let mut positions = Vec::new();
        for (i, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(SceneError::NonFinite {
                    index: i,
                    value: p.to_array(),
                });
            }
            // +0.0 and -0.0 are the same point.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits);
            let id = *weld.entry(key).or_insert_with(|| {
                positions.push(*p);
                (positions.len() - 1) as u32
            });
            remap.push(id);
        }
        // Validate faces.
        let mut faces = Vec::with_capacity(self.faces.len());
        let mut face_indices = Vec::new();
        let any_normals = self.normals.iter().any(Option::is_some);
        let mut corner_normals = Vec::new();
        for (f, (verts, mat, obj)) in self.faces.iter().enumerate() {
            if verts.len() < 3 {
                return Err(SceneError::TooFewVertices {
                    face: f,
                    len: verts.len(),
                });
            }
            if *mat as usize >= materials.len() {
                return Err(SceneError::BadMaterial {
                    face: f,
                    material: *mat,
                    count: materials.len(),
                });
            }
            let start = face_indices.len() as u32;
            for &v in verts {
                let w = *remap.get(v as usize).ok_or(SceneError::BadIndex {
                    face: f,
                    index: v,
                    count: self.positions.len(),
                })?;
                face_indices.push(w);
            }
            if any_normals {
                match &self.normals[f] {
                    Some(n) if n.len() == verts.len() && n.iter().all(|v| v.is_finite()) => {
                        corner_normals.extend(n.iter().map(|v| v.normalize_or_zero()));
                    }
                    Some(n) => {
                        return Err(SceneError::BadNormals {
                            face: f,
                            normals: n.len(),
                            vertices: verts.len(),
                        });
                    }
                    None => corner_normals.extend(std::iter::repeat_n(Vec3::ZERO, verts.len())),
                }
            }
            faces.push(Face {
                start,
                len: verts.len() as u32,
                material: *mat,
                object: *obj,
            });
        }
        let mut scene = Scene {
            positions,
            face_indices,
            faces,
            materials,
            objects: self.objects,
            lights: self.lights,
            ambient: self.ambient,
            corner_normals,
            csg: self.csg,
            triangles: Vec::new(),
            triangle_face: Vec::new(),
            triangle_corners: Vec::new(),
            concave_faces: 0,
            traits: OnceLock::new(),
            intersections: OnceLock::new(),
            edges: OnceLock::new(),
            convex: OnceLock::new(),
        };
        scene.triangulate();
        Ok(scene)
    }
}

/// An immutable, validated scene. Face ids are indices into [`Scene::faces`].
#[derive(Debug)]
pub struct Scene {
    positions: Vec<Vec3>,
    face_indices: Vec<u32>,
    faces: Vec<Face>,
    materials: Vec<Material>,
    objects: Vec<Object>,
    lights: Vec<Light>,
    ambient: Vec3,
    // OBJ normals per face corner (parallel to face_indices), zero where none; empty when
    // the scene has none at all.
    corner_normals: Vec<Vec3>,
    csg: Option<Csg>,
    triangles: Vec<[u32; 3]>,
    triangle_face: Vec<u32>,
    triangle_corners: Vec<[u32; 3]>,
    concave_faces: usize,
    traits: OnceLock<SceneTraits>,
    intersections: OnceLock<Intersections>,
    edges: OnceLock<EdgeList>,
    convex: OnceLock<Vec<bool>>,
}

impl Clone for Scene {
    fn clone(&self) -> Self {
        Self {
            positions: self.positions.clone(),
            face_indices: self.face_indices.clone(),
            faces: self.faces.clone(),
            materials: self.materials.clone(),
            objects: self.objects.clone(),
            lights: self.lights.clone(),
            ambient: self.ambient,
            corner_normals: self.corner_normals.clone(),
            csg: self.csg,
            triangles: self.triangles.clone(),
            triangle_face: self.triangle_face.clone(),
            triangle_corners: self.triangle_corners.clone(),
            concave_faces: self.concave_faces,
            traits: OnceLock::new(),
            intersections: OnceLock::new(),
            edges: OnceLock::new(),
            convex: OnceLock::new(),
        }
    }
}

impl Scene {
    fn triangulate(&mut self) {
        let mut tris = Vec::with_capacity(self.faces.len());
        let mut tf = Vec::with_capacity(self.faces.len());
        let mut corners = Vec::with_capacity(self.faces.len());
        let mut concave = 0;
        let mut poly = Vec::new();
        for (id, f) in self.faces.iter().enumerate() {
            let idx = &self.face_indices[f.start as usize..(f.start + f.len) as usize];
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
    /// Lights.
    #[must_use]
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }
    /// Ambient intensity `I_a`.
    #[must_use]
    pub fn ambient(&self) -> Vec3 {
        self.ambient
    }
    /// The shared triangulation: welded vertex indices of each triangle.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Face id of each triangle of [`Scene::triangles`].
    #[must_use]
    pub fn triangle_faces(&self) -> &[u32] {
        &self.triangle_face
    }
    /// The face corners each triangle of [`Scene::triangles`] uses: indices into the corner
    /// arrays (corner `i` of face `f` is `faces()[f].start + i`), in the triangle's vertex
    /// order, for per-corner attributes such as normals.
    #[must_use]
    pub fn triangle_corners(&self) -> &[[u32; 3]] {
        &self.triangle_corners
    }
    /// Number of faces that were ear-clipped because a fan would not cover them.
    #[must_use]
    pub fn concave_face_count(&self) -> usize {
        self.concave_faces
    }
    /// The scene's traits, computed on first use and then kept.
    pub fn traits(&self) -> &SceneTraits {
        self.traits.get_or_init(|| SceneTraits::compute(self))
    }
    /// The scene's boolean operation, if it has one.
    #[must_use]
    pub fn csg(&self) -> Option<Csg> {
        self.csg
    }
    /// The edge list of the welded mesh, computed on first use and then kept.
    pub fn edges(&self) -> &EdgeList {
        self.edges.get_or_init(|| EdgeList::compute(self))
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
    /// Per object, whether it is convex ([`crate::traits::convex_objects`]), computed on first
    /// use and then kept.
    #[must_use]
    pub fn convex_objects(&self) -> &[bool] {
        self.convex
            .get_or_init(|| crate::traits::convex_objects(self))
    }

    /// Which faces intersect, computed on first use and then kept.
    #[must_use]
    pub fn intersections(&self) -> &Intersections {
        self.intersections
            .get_or_init(|| Intersections::compute(self))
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
    /// The same scene with every position mapped by `f` (used by stress tests:
    /// translation, scaling). Topology, ids and materials are kept.
    ///
    /// # Errors
    /// [`SceneError`] when `f` maps a position to a non-finite one.
    pub fn map_positions(&self, f: impl Fn(Vec3) -> Vec3) -> Result<Scene, SceneError> {
        let mut b = SceneBuilder::new();
        for p in &self.positions {
            b.position(f(*p));
        }
        b.materials = self.materials.clone();
        b.lights = self.lights.clone();
        b.ambient = self.ambient;
        b.csg = self.csg;
        for (id, face) in self.faces.iter().enumerate() {
            if b.objects.len() <= face.object as usize {
                b.object(self.objects[face.object as usize].name.clone());
            }
            match self.obj_normals(id as u32) {
                Some(n) => b.face_with_normals(self.face_vertices(id as u32), n, face.material),
                None => b.face(self.face_vertices(id as u32), face.material),
            };
        }
        b.build()
    }
}
