//! The fixed-point grid of scan conversion: vertices snapped to [`SUBPIXEL_BITS`] = 14 bits
//! (1/16384 pixel, far inside the 1e-3 pixel tie band), and planes over the image
//! ([`ScreenPlane`]) for nearness and attributes. O(1) per point. Ties: snapping rounds to
//! the nearest grid point, halves away from zero.

use glam::{DVec2, I64Vec2};

/// Sub-pixel precision of snapped vertices, in bits.
pub const SUBPIXEL_BITS: u32 = 14;
pub(crate) const ONE: i64 = 1 << SUBPIXEL_BITS;
pub(crate) const HALF: i64 = ONE / 2;

/// A plane over the image, `value = a x + b y + c` at pixel coordinates `(x, y)`
/// (pixel centres at `+0.5`); used for the nearness (see [`crate::View`]) and attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenPlane {
    /// d/dx.
    pub a: f64,
    /// d/dy.
    pub b: f64,
    /// Value at (0, 0).
    pub c: f64,
}

impl ScreenPlane {
    /// The value at pixel centre `(x, y)`.
    #[must_use]
    #[inline]
    pub fn at_centre(&self, x: u32, y: u32) -> f64 {
        self.a * (f64::from(x) + 0.5) + self.b * (f64::from(y) + 0.5) + self.c
    }
}

/// A pixel coordinate snapped to the fixed-point grid of [`SUBPIXEL_BITS`] bits (round to
/// nearest): the vertex positions every rasterizer and the 2D clipper share.
#[must_use]
#[inline]
pub fn snap(v: f64) -> i64 {
    (v * ONE as f64).round() as i64
}

/// The fixed-point point of pixel coordinates `p` ([`snap`] on both axes).
#[must_use]
#[inline]
pub fn snap_point(p: DVec2) -> I64Vec2 {
    I64Vec2::new(snap(p.x), snap(p.y))
}

/// Pixel coordinates of a fixed-point point.
#[must_use]
#[inline]
pub fn unsnap(p: I64Vec2) -> DVec2 {
    DVec2::new(p.x as f64, p.y as f64) / ONE as f64
}

/// Largest fixed-point coordinate magnitude [`RasterPolygon`](crate::raster::RasterPolygon) accepts (2^30: 65536 pixels,
/// four times the largest image side), so that its exact i64 arithmetic cannot overflow.
pub const MAX_FIXED: i64 = 1 << 30;
