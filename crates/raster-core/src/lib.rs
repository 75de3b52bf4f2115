//! The shared vocabulary of the realism renderers: scene, camera, clipping, scan conversion,
//! framebuffers, the visible set and ray queries.
//!
//! Every hidden-surface method of the workspace turns a prepared [`View`] into a
//! [`VisibleSet`] (CONVENTIONS.md: the id of the nearest face at every pixel centre), so any
//! two methods can be compared pixel for pixel with [`VisibleSet::compare`]. This crate does
//! no IO and never prints: it takes validated values and returns results with reports.
//!
//! The crate is built in layers, each a module that imports only the layers below it (a
//! tidy test enforces it):
//!
//! | layer | holds | may import |
//! |---|---|---|
//! | [`numeric`] | rounding bounds (`gamma`), counters that add up (`Tally`, `counters!`) | nothing |
//! | [`geom`] | predicates, planes, polygons, triangulation, bounds, homogeneous clipping | `numeric` |
//! | [`raster`] | snapping, scan conversion, screen planes and polygons, 2D regions, framebuffers | `numeric`, `geom` |
//! | [`ray`] | watertight rays, triangle sets, the BVH and every ray query | `numeric`, `geom` |
//! | [`scene`] | the mesh, the scene, its builder and analyses (topology, properties, normals) | the four above |
//! | [`view`] | camera, `View`, vertex and triangle stages, screen polygons, `Shot` | the five above |
//! | [`method`] | `HiddenSurface`, `VisibleSet` and its comparison, line contracts, bands | every layer |
//!
//! The types most callers need are re-exported here; the flat module paths of 0.1
//! (`raster_core::bvh`, `raster_core::polygon`, `raster_core::traits`, ...) stay as facades.
//!
//! ```
//! use glam::{DVec3, Vec3};
//! use raster_core::{Camera, Projection, SceneBuilder, View, BACKGROUND};
//!
//! // One triangle in front of a camera on the +z axis.
//! let mut b = SceneBuilder::new();
//! let v = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]
//!     .map(|p| b.position(p));
//! b.face(&v, 0);
//! let scene = b.build()?;
//! let camera = Camera::new(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y,
//!     Projection::Perspective { fovy_deg: 40.0 }, 1.0, 10.0)?;
//! let view = View::new(&scene, &camera, 64, 64)?;
//! // Ray queries: the centre pixel sees face 0 at depth 5.
//! let (o, d) = view.pixel_ray(32, 32);
//! let hit = view.bvh().closest_hit(o, d, 1.0, 10.0).expect("hit");
//! assert_eq!(hit.face, 0);
//! assert!((hit.t - 5.0).abs() < 1e-9);
//! // The corner pixel sees nothing.
//! let (o, d) = view.pixel_ray(0, 0);
//! assert!(view.bvh().closest_hit(o, d, 1.0, 10.0).is_none());
//! # let _ = BACKGROUND;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// First, so that `counters!` is in scope in every layer.
#[macro_use]
pub mod numeric;

pub mod geom;
pub mod method;
pub mod raster;
pub mod ray;
pub mod scene;
pub mod view;

mod compat;

pub use compat::{
    bands, bounds, bvh, camera, clip, clip2d, framebuffer, lines, normals, polygon, predicates,
    prepare, topology, traits, triangulate, visible,
};

pub use geom::ClipScratch;
pub use geom::{Aabb, Dop8, Dop14, Interval, Plane, Polygon, Rect, Side, Sphere, Split};
pub use method::{
    Comparison, Domain, DomainError, EdgeSelection, HiddenLine, HiddenSurface,
    LINE_CHECK_MAX_PIXELS, LineCheck, LineKind, LineSegment, MIN_FACE_PX, Rendered, RenderedLines,
    Report, Requirement, TieKind, VisibleLines, VisibleSet, check_lines, line_check_size,
    median_face_px,
};
pub use raster::{
    Buffer, FillRule, Framebuffer, MaskBuffer, RasterPolygon, RasterTriangle, RectCover, Region,
    SUBPIXEL_BITS, ScreenPlane, ScreenPolygon,
};
pub use ray::{
    BuildPreset, Bvh, Frustum, Hit, LeafList, LightBufferStats, LightEntry, LightOBuffer,
    LightSource, PrimaryBounds, RayGroup, SurfacePoint, TraversalStats, TriangleHit, TriangleSet,
    WatertightRay,
};
pub use scene::{
    BACKGROUND, CornerNormals, Csg, CsgOp, Edge, EdgeClass, EdgeFace, EdgeList, Face,
    Intersections, Light, Material, Mesh, NormalSource, NormalWeighting, Object, Scene,
    SceneBuilder, SceneError, SceneTraits, SectionError, SectionPlane, Sectioned,
    default_cap_material, face_normals,
};
#[allow(deprecated)]
pub use view::Fragment;
pub use view::{
    BinnedTriangles, Camera, CameraError, MAX_DIMENSION, MAX_PIXELS, PixelFragment, PrepareReport,
    Projection, ScreenVertex, Shot, TriangleSample, View, ViewError,
};

/// The vector types of this crate's API (glam, one version for the whole workspace),
/// re-exported so that a user need not pin the same glam.
pub use glam;

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
