//! [`SceneBuilder`]: collects positions, faces, materials, lights and a boolean operation,
//! then validates, welds and triangulates them into a [`Scene`]; and [`Scene::map_positions`],
//! which rebuilds a scene through it.
//!
//! Welding is exact: bit-identical f32 coordinates (+0 and -0 alike) share one index, O(n)
//! expected with a hash map. Degenerate input gets a [`SceneError`]: no faces, non-finite
//! coordinates, faces of fewer than three vertices, indices, normals or materials out of
//! range, a CSG pair that is not two different objects.

use std::collections::HashMap;

use glam::Vec3;

use crate::scene::mesh::{BACKGROUND, Face, Material, Mesh, Object};
use crate::scene::world::{Csg, Light, Scene};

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
    /// A face's given triangles refer to a corner it does not have.
    #[error("face {face}: a given triangle refers to corner {corner} of {len}")]
    BadTriangle {
        /// Face id.
        face: usize,
        /// The bad corner.
        corner: u32,
        /// Its number of corners.
        len: usize,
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
    // Faces with their own triangulation: face id -> triangles of corner positions.
    given_triangles: HashMap<u32, Vec<[u32; 3]>>,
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
    /// Adds a face with its own triangulation: `triangles` are corner positions in
    /// `vertices` (used as given, never re-triangulated), and `normals` one per corner where
    /// given.
    pub fn face_with_triangles(
        &mut self,
        vertices: &[u32],
        normals: Option<&[Vec3]>,
        triangles: &[[u32; 3]],
        material: u32,
    ) -> u32 {
        let id = match normals {
            Some(n) => self.face_with_normals(vertices, n, material),
            None => self.face(vertices, material),
        };
        self.given_triangles.insert(id, triangles.to_vec());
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
            if let Some(t) = self.given_triangles.get(&(f as u32))
                && let Some(&corner) = t.iter().flatten().find(|&&k| k as usize >= verts.len())
            {
                return Err(SceneError::BadTriangle {
                    face: f,
                    corner,
                    len: verts.len(),
                });
            }
            faces.push(Face {
                start,
                len: verts.len() as u32,
                material: *mat,
                object: *obj,
            });
        }
        let mesh = Mesh::new(
            positions,
            face_indices,
            faces,
            materials,
            self.objects,
            corner_normals,
            self.given_triangles,
        );
        Ok(Scene::new(mesh, self.lights, self.ambient, self.csg))
    }
}

impl Scene {
    /// The same scene with every position mapped by `f` (used by stress tests:
    /// translation, scaling). Topology, ids and materials are kept.
    ///
    /// # Errors
    /// [`SceneError`] when `f` maps a position to a non-finite one.
    pub fn map_positions(&self, f: impl Fn(Vec3) -> Vec3) -> Result<Scene, SceneError> {
        let mut b = SceneBuilder::new();
        for p in self.positions() {
            b.position(f(*p));
        }
        b.materials = self.materials().to_vec();
        b.lights = self.lights().to_vec();
        b.ambient = self.ambient();
        b.csg = self.csg();
        for (id, face) in self.faces().iter().enumerate() {
            if b.objects.len() <= face.object as usize {
                b.object(self.objects()[face.object as usize].name.clone());
            }
            let id = id as u32;
            match (self.given_triangles(id), self.obj_normals(id)) {
                (Some(t), n) => b.face_with_triangles(self.face_vertices(id), n, t, face.material),
                (None, Some(n)) => b.face_with_normals(self.face_vertices(id), n, face.material),
                (None, None) => b.face(self.face_vertices(id), face.material),
            };
        }
        b.build()
    }
}
