//! The pixel grid: snapping to fixed point, scan conversion of triangles and of any polygon
//! by exact edge functions with the top-left rule, planes over the image, exact 2D regions
//! on the same grid (boolean operations through iOverlay) and framebuffers.
//!
//! May import: [`crate::numeric`] and [`crate::geom`]. It never sees the scene or the view:
//! it takes screen-space points and planes. Files import one another directly, never
//! through this module's re-exports: `fixed` imports nothing, `triangle`, `polygon` and
//! `region` import `fixed`, `framebuffer` nothing.

pub(crate) mod fixed;
pub(crate) mod framebuffer;
pub(crate) mod polygon;
pub(crate) mod region;
#[cfg(test)]
mod tests;
pub(crate) mod triangle;

pub use fixed::{MAX_FIXED, SUBPIXEL_BITS, ScreenPlane, snap, snap_point, unsnap};
pub use framebuffer::{Buffer, Framebuffer, MaskBuffer};
pub use polygon::{FillRule, RasterPolygon, ScreenPolygon};
pub use region::{RangeError, Region, WIDE_LIMIT};
pub use triangle::{NoCentres, RasterTriangle, RectCover, SnappedTriangle, setup_triangle};
