//! The ray engine: watertight ray–triangle tests, triangle sets and the BVH every ray query
//! of the workspace goes through (ray casting, Whitted's primary, shadow, reflection and
//! refraction rays, radiosity's form factors, Appel's ray counts).
//!
//! May import: [`crate::numeric`] and [`crate::geom`] only. It never sees the scene, the
//! camera or the view: callers hand it triangles in whatever space they work in (view space
//! for a view, world space for a scene) as a [`TriangleSet`].
//!
//! The files split the BVH by operation: `bvh` (the tree, its build and the shared leaf
//! tests), `single` (single rays), `leaves` (tile leaf lists and shadow rays against them),
//! `bundle` (ray bundles with occlusion), `light_buffer` (a light's O-buffer sampled at
//! given points: every surface on each point's shadow ray), `frustum` (bundle frusta), `primary` (projected
//! bounds of primary rays), `slab` (boxes and slab tests), `triangles` (triangle sets, hits,
//! brute force) and `watertight` (the ray–triangle test). Within the folder a file imports
//! only files below it in that list's dependency order (watertight ← triangles ← slab ←
//! primary ← bvh ← single, frustum ← leaves ← bundle, watertight ← light_buffer), never through this module's re-exports.
//!
//! Build O(n log n), query O(log n) expected. Ties: among hits at exactly the same `t` the
//! smallest face id wins (then the smallest triangle index), so every query path and the
//! brute-force loop ([`TriangleSet::closest_hit_brute`]) return the same hit, bit for bit,
//! whatever the traversal order.

mod bundle;
mod bvh;
mod frustum;
mod leaves;
mod light_buffer;
mod primary;
mod single;
mod slab;
#[cfg(test)]
mod tests;
mod triangles;
mod watertight;

pub use bundle::{RayGroup, TraversalStats};
pub use bvh::{BuildPreset, Bvh};
pub use frustum::Frustum;
pub use leaves::LeafList;
pub use light_buffer::{LightBufferStats, LightEntry, LightOBuffer, LightSource};
pub use primary::PrimaryBounds;
pub(crate) use triangles::brute;
pub use triangles::{Hit, TriangleSet};
pub use watertight::{SurfacePoint, TriangleHit, WatertightRay};
