//! The scene: a [`Mesh`] with what lights it (lights, ambient), its boolean operation, and
//! the analyses computed once, on first use, and kept (properties, the edge list,
//! intersections, convex objects).
//!
//! A [`Scene`] is built once from validated values ([`crate::scene::SceneBuilder`]) and
//! never changes. It dereferences to its [`Mesh`], so `scene.positions()` and every mesh
//! accessor read as before, and every analysis that takes `&Mesh` accepts `&scene`.

use std::sync::OnceLock;

use glam::Vec3;

use crate::scene::convex::convex_objects;
use crate::scene::intersections::Intersections;
use crate::scene::mesh::Mesh;
use crate::scene::properties::SceneTraits;
use crate::scene::topology::EdgeList;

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
/// [`Mesh::objects`]); the other objects are drawn as they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Csg {
    /// The operation.
    pub op: CsgOp,
    /// First operand.
    pub a: u32,
    /// Second operand.
    pub b: u32,
}

/// An immutable, validated scene. Face ids are indices into [`Mesh::faces`].
#[derive(Debug)]
pub struct Scene {
    mesh: Mesh,
    lights: Vec<Light>,
    ambient: Vec3,
    csg: Option<Csg>,
    traits: OnceLock<SceneTraits>,
    intersections: OnceLock<Intersections>,
    edges: OnceLock<EdgeList>,
    convex: OnceLock<Vec<bool>>,
}

impl Clone for Scene {
    fn clone(&self) -> Self {
        Self::new(
            self.mesh.clone(),
            self.lights.clone(),
            self.ambient,
            self.csg,
        )
    }
}

impl std::ops::Deref for Scene {
    type Target = Mesh;
    fn deref(&self) -> &Mesh {
        &self.mesh
    }
}

impl Scene {
    /// The scene of a mesh and its lighting, with no analysis computed yet.
    pub(super) fn new(mesh: Mesh, lights: Vec<Light>, ambient: Vec3, csg: Option<Csg>) -> Self {
        Self {
            mesh,
            lights,
            ambient,
            csg,
            traits: OnceLock::new(),
            intersections: OnceLock::new(),
            edges: OnceLock::new(),
            convex: OnceLock::new(),
        }
    }
    /// The plain mesh (what [`Scene`] dereferences to).
    #[must_use]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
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
    /// The scene's traits, computed on first use and then kept.
    pub fn traits(&self) -> &SceneTraits {
        self.traits
            .get_or_init(|| SceneTraits::of_mesh(&self.mesh, self.edges()))
    }
    /// The scene's boolean operation, if it has one.
    #[must_use]
    pub fn csg(&self) -> Option<Csg> {
        self.csg
    }
    /// The edge list of the welded mesh, computed on first use and then kept.
    pub fn edges(&self) -> &EdgeList {
        self.edges.get_or_init(|| EdgeList::compute(&self.mesh))
    }
    /// Per object, whether it is convex ([`crate::scene::convex_objects`]), computed on first
    /// use and then kept.
    #[must_use]
    pub fn convex_objects(&self) -> &[bool] {
        self.convex.get_or_init(|| convex_objects(&self.mesh))
    }
    /// Which faces intersect, computed on first use and then kept.
    #[must_use]
    pub fn intersections(&self) -> &Intersections {
        self.intersections
            .get_or_init(|| Intersections::compute(&self.mesh))
    }
}

impl SceneTraits {
    /// The traits of `scene` (its mesh with its edge list: [`SceneTraits::of_mesh`]).
    #[must_use]
    pub fn compute(scene: &Scene) -> Self {
        Self::of_mesh(scene.mesh(), scene.edges())
    }
}
