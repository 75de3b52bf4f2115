//! The shared vocabulary of the realism renderers: scene, camera, clipping, scan conversion,
//! framebuffers, the visible set and ray queries.
//!
//! Every hidden-surface method of the workspace turns a prepared [`View`] into a
//! [`VisibleSet`] (CONVENTIONS.md: the id of the nearest face at every pixel centre), so any
//! two methods can be compared pixel for pixel with [`VisibleSet::compare`]. This crate does
//! no IO and never prints: it takes validated values and returns results with reports.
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

pub mod bands;
pub mod bounds;
pub mod bvh;
pub mod camera;
pub mod clip;
pub mod clip2d;
pub mod framebuffer;
pub mod lines;
pub mod method;
pub mod normals;
pub mod polygon;
pub mod predicates;
pub mod prepare;
pub mod raster;
pub mod ray;
pub mod scene;
pub mod topology;
pub mod traits;
pub mod triangulate;
pub mod view;
pub mod visible;

pub use bounds::{Aabb, Dop8, Dop14, Interval, Rect, Sphere};
pub use bvh::{
    BuildPreset, Bvh, Frustum, Hit, LeafList, PrimaryBounds, RayGroup, TraversalStats, TriangleSet,
};
pub use camera::{Camera, CameraError, Projection};
pub use clip2d::Region;
pub use framebuffer::{Buffer, Framebuffer, MaskBuffer};
pub use lines::{
    EdgeSelection, HiddenLine, LineCheck, LineKind, LineSegment, RenderedLines, VisibleLines,
    check_lines,
};
pub use method::{Domain, DomainError, HiddenSurface, Rendered, Report, Requirement};
pub use normals::{CornerNormals, NormalSource, NormalWeighting, face_normals};
pub use polygon::{ClipScratch, Plane, Polygon, ScreenPolygon, Split};
pub use predicates::Side;
pub use prepare::{BinnedTriangles, PixelFragment, ScreenVertex};
pub use raster::{FillRule, RasterPolygon, RasterTriangle, RectCover, SUBPIXEL_BITS, ScreenPlane};
pub use ray::{SurfacePoint, TriangleHit, WatertightRay};
pub use scene::{
    BACKGROUND, Csg, CsgOp, Face, Light, Material, Object, Scene, SceneBuilder, SceneError,
};
pub use topology::{Edge, EdgeClass, EdgeFace, EdgeList};
pub use traits::{Intersections, SceneTraits};
pub use view::{Fragment, MAX_DIMENSION, MAX_PIXELS, PrepareReport, View, ViewError};
pub use visible::{Comparison, TieKind, VisibleSet};

/// The vector types of this crate's API (glam, one version for the whole workspace),
/// re-exported so that a user need not pin the same glam.
pub use glam;

/// A scene with a camera and an image size: everything one render needs.
#[derive(Debug, Clone)]
pub struct Shot {
    /// The scene.
    pub scene: Scene,
    /// The camera.
    pub camera: Camera,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl Shot {
    /// Prepares the view of this shot.
    ///
    /// # Errors
    /// [`ViewError`] when the image size is zero or over the caps ([`MAX_DIMENSION`],
    /// [`MAX_PIXELS`]).
    pub fn view(&self) -> Result<View<'_>, ViewError> {
        View::new(&self.scene, &self.camera, self.width, self.height)
    }
}

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
