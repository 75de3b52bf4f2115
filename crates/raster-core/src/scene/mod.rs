//! The scene: the plain mesh (positions, faces, materials, objects, the shared triangulation,
//! corner normals), the scene around it (lights, ambient, CSG, cached analyses), its builder,
//! section views (`section`: the scene cut by a plane, capped),
//! and the analyses of a mesh: topology (the edge list), properties (closed, oriented,
//! degenerate, non-planar, concave, material classes), intersections, convex objects and
//! normals.
//!
//! May import: the layers below ([`crate::numeric`], [`crate::geom`], [`crate::raster`],
//! [`crate::ray`]). The analyses take a [`Mesh`], so they never depend on [`Scene`], which
//! caches them: `mesh` ← `normals`, `topology`, `convex`, `intersections` ← `properties` ←
//! `world` ← `builder` ← `section`. Files import one another directly, never through these re-exports.

pub(crate) mod builder;
pub(crate) mod convex;
pub(crate) mod intersections;
pub(crate) mod mesh;
pub(crate) mod normals;
pub(crate) mod properties;
pub(crate) mod section;
#[cfg(test)]
mod tests;
pub(crate) mod topology;
pub(crate) mod world;

pub use builder::{SceneBuilder, SceneError};
pub use convex::{CONVEX_TOLERANCE, convex_objects};
pub use intersections::{Intersections, crossing_segment, intersecting_pairs, triangles_intersect};
pub use mesh::{BACKGROUND, Face, Material, Mesh, Object};
pub use normals::{CornerNormals, NormalSource, NormalWeighting, face_normals};
pub use properties::SceneTraits;
pub use section::{
    Cap, SectionError, SectionPlane, SectionReport, Sectioned, default_cap_material,
};
pub use topology::{Edge, EdgeClass, EdgeFace, EdgeList};
pub use world::{Csg, CsgOp, Light, Scene};
