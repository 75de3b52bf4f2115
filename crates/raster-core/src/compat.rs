//! The module paths of the flat layout before the layers (0.1): each a facade that
//! re-exports the items it held from their layer, so that `raster_core::bvh::Bvh`,
//! `raster_core::polygon::Plane`, `raster_core::traits::SceneTraits` and the rest keep
//! working (lyon's facade style). New code names the layers (`raster_core::ray::Bvh`).
//!
//! May import: every layer (it is the top, beside the crate root); no layer imports it.

/// Former path of the band driver: now [`crate::method`].
pub mod bands {
    pub use crate::method::bands::{
        BAND, BandOut, Bins, Streamed, clamp_depth, render_bands, render_bands_of,
        render_face_bands, render_face_bands_of, stream_bands,
    };
}

/// Former path of the bounding volumes: now [`crate::geom`].
pub mod bounds {
    pub use crate::geom::bounds::{Aabb, Dop8, Dop14, Interval, Rect, Sphere};
}

/// Former path of the BVH: now [`crate::ray`].
pub mod bvh {
    pub use crate::ray::{
        BuildPreset, Bvh, Frustum, Hit, LeafList, PrimaryBounds, RayGroup, TraversalStats,
        TriangleSet,
    };
}

/// Former path of the camera: now [`crate::view`].
pub mod camera {
    pub use crate::view::camera::{Camera, CameraError, MAX_COORDINATE, Projection};
}

/// Former path of homogeneous clipping: now [`crate::geom`].
pub mod clip {
    pub use crate::geom::clip::ClipVolume;
}

/// Former path of exact 2D regions: now [`crate::raster`] (`region`).
pub mod clip2d {
    pub use crate::raster::region::{RangeError, Region};
}

/// Former path of the framebuffers: now [`crate::raster`].
pub mod framebuffer {
    pub use crate::raster::framebuffer::{Buffer, Framebuffer, MaskBuffer};
}

/// Former path of the hidden-line contract and check: now [`crate::method`].
pub mod lines {
    pub use crate::method::lines::{
        EdgeSelection, HiddenLine, LineCheck, LineKind, LineSegment, RenderedLines, VisibleLines,
        check_lines,
    };
}

/// Former path of normals: now [`crate::scene`].
pub mod normals {
    pub use crate::scene::normals::{CornerNormals, NormalSource, NormalWeighting, face_normals};
}

/// Former path of planes, polygons and screen polygons: now [`crate::geom`],
/// [`crate::raster`] (`ScreenPolygon`) and [`crate::numeric`] (`gamma`).
pub mod polygon {
    pub use crate::geom::clip::ClipScratch;
    pub use crate::geom::plane::Plane;
    pub use crate::geom::polygon::{Polygon, Split, is_convex};
    pub use crate::numeric::gamma;
    pub use crate::raster::polygon::ScreenPolygon;
}

/// Former path of the exact predicates: now [`crate::geom`].
pub mod predicates {
    pub use crate::geom::predicates::{
        SegmentIntersection, Side, incircle, orient2d, orient3d, segment_intersection,
        side_of_plane,
    };
}

/// Former path of the vertex and triangle stages: now [`crate::view`].
pub mod prepare {
    pub use crate::view::prepare::{
        BinnedTriangles, PixelFragment, SMALL_TRIANGLE_PIXELS, ScreenVertex,
    };
}

/// Former path of the edge list: now [`crate::scene`].
pub mod topology {
    pub use crate::scene::topology::{Edge, EdgeClass, EdgeFace, EdgeList};
}

/// Former path of the scene properties (which held no Rust traits), intersections and
/// convex objects: now [`crate::scene`].
pub mod traits {
    pub use crate::scene::convex::{CONVEX_TOLERANCE, convex_objects};
    pub use crate::scene::intersections::{
        Intersections, crossing_segment, intersecting_pairs, triangles_intersect,
    };
    pub use crate::scene::properties::SceneTraits;
}

/// Former path of triangulation: now [`crate::geom`].
pub mod triangulate {
    pub use crate::geom::triangulate::{TriangulationKind, newell_normal, triangulate_polygon};
}

/// Former path of the visible set: now [`crate::method`].
pub mod visible {
    pub use crate::method::visible::{
        Comparison, DEPTH_TOLERANCE, EDGE_TOLERANCE_PX, NO_TRIANGLE, TieKind, VisibleSet,
        classify_difference, clip_tie, depth_tie, edge_distance, edge_tie, face_depth,
    };
}
