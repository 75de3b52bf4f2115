//! A scene seen by a camera at an image size: the camera, the prepared [`View`] (view-space
//! positions, projection, nearness planes, pixel rays, the view's triangle set and BVH), the
//! vertex and triangle stages every rasterizing method shares, the view's polygons and
//! screen polygons, edge classification for a view, and [`Shot`].
//!
//! May import: the layers below ([`crate::numeric`], [`crate::geom`], [`crate::raster`],
//! [`crate::ray`], [`crate::scene`]). `camera` imports nothing of the layer, `space` imports
//! `camera`, `polygons` and `shot` import `space`, and `prepare` and `edges` import `space`
//! and call `polygons`' methods (clipping, facing); files import one another directly,
//! never through these re-exports.

pub(crate) mod camera;
pub(crate) mod edges;
pub(crate) mod polygons;
pub(crate) mod prepare;
pub(crate) mod shot;
pub(crate) mod space;

pub use camera::{Camera, CameraError, MAX_COORDINATE, Projection};
pub use prepare::{BinnedTriangles, PixelFragment, SMALL_TRIANGLE_PIXELS, ScreenVertex};
pub use shot::Shot;
#[allow(deprecated)]
pub use space::Fragment;
pub use space::{MAX_DIMENSION, MAX_PIXELS, PrepareReport, TriangleSample, View, ViewError};
