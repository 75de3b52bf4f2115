//! Geometry in f64 with exact decisions: predicates (Shewchuk's, through `robust`), planes
//! with error bounds, polygons and their splitting, triangulation, bounding volumes and
//! homogeneous clipping.
//!
//! May import: [`crate::numeric`] only. Nothing here knows a scene, a camera, a pixel or a
//! ray: these are the shapes and tests the layers above build on. Files import one another
//! directly (`crate::geom::plane`), never through this module's re-exports:
//! `predicates` and `triangulate` import nothing, `plane` imports both, `polygon` imports
//! `plane`, `predicates` and `triangulate`, `bounds` and `clip` only [`crate::numeric`].

pub(crate) mod bounds;
pub(crate) mod clip;
pub(crate) mod plane;
pub(crate) mod polygon;
pub(crate) mod predicates;
pub(crate) mod triangulate;

pub use bounds::{Aabb, Dop8, Dop14, Interval, Rect, Sphere};
pub use clip::{ClipScratch, ClipVolume};
pub use plane::Plane;
pub use polygon::{Polygon, Split, is_convex};
pub use predicates::{
    SegmentIntersection, Side, incircle, orient2d, orient3d, segment_intersection, side_of_plane,
};
pub use triangulate::{TriangulationKind, newell_normal, triangulate_polygon};
