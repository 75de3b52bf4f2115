//! Exact fill of any screen polygon, and the clipped screen polygon of a face.
//!
//! [`RasterPolygon`] fills any polygon — convex, concave, several contours with holes, by the
//! non-zero or the even-odd rule — with the same rules, exactly: a centre `(X, Y)` on no edge
//! is inside when the polygon winds around it; one on an edge is decided as the point
//! `(X + e, Y + e^2)` for an infinitesimal `e` would be, which is what the top-left rule
//! does. So a polygon covers exactly the centres its triangles cover, pieces of a split
//! cover each centre once, and coverage never depends on how a region was cut up (given the
//! same snapped vertices: a collinear vertex that snapping dents inward changes coverage
//! only within 1/16384 pixel of an edge). Each row crosses each active edge at a rational x,
//! compared with the centres in exact i64 arithmetic and stepped from row to row by a
//! constant increment (edge coherence; an edge table sorted by first row and an active edge
//! list). Cost O(e log e) per row for e active edges. Coordinates are limited to
//! [`MAX_FIXED`] (65536 pixels).

use glam::{DVec2, DVec4, I64Vec2};

use crate::raster::fixed::{HALF, MAX_FIXED, ONE, ScreenPlane, snap_point};

/// A polygon clipped to the view volume, in clip space and in pixel coordinates, with the
/// nearness plane of the unclipped polygon's own plane (a split piece's plane is its
/// source's to within the rounding of the crossing points, far inside the depth tie band).
/// Ready for [`crate::raster::RasterPolygon::from_screen`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenPolygon {
    /// Face id.
    pub face: u32,
    /// A piece of a split, or clipped by the view volume.
    pub split: bool,
    /// Clipped vertices in clip space `(x / hx, y / hy, depth, w)` ([`View::to_clip`](crate::View::to_clip)).
    pub clip: Vec<DVec4>,
    /// The same vertices in pixel coordinates (y down).
    pub screen: Vec<DVec2>,
    /// Nearness over the image: larger is nearer ([`View::nearness_range`](crate::View::nearness_range)).
    pub nearness: ScreenPlane,
}

/// How several contours (or a self-overlapping one) make a region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FillRule {
    /// Inside where the winding number is not zero.
    #[default]
    NonZero,
    /// Inside where the winding number is odd (holes need no orientation).
    EvenOdd,
}

/// One non-horizontal polygon edge, set up for rows `y0..=y1`: at row `y` the first pixel
/// whose centre has the edge's crossing on its left (or on it) is `ceil(m / den)` with
/// `m = m0 + (y - y0) step`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FillEdge {
    y0: u32,
    y1: u32,
    m0: i64,
    step: i64,
    den: i64,
    wind: i8,
}

/// A polygon of any shape ready for scan conversion: the same pixel-centre, top-left and
/// snapping rules as [`RasterTriangle`](crate::raster::RasterTriangle) (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct RasterPolygon {
    /// Face id.
    pub face: u32,
    /// Nearness plane (larger is nearer).
    pub nearness: ScreenPlane,
    /// Inclusive pixel bounds `x0, y0, x1, y1` of centres that can be inside.
    pub bbox: [u32; 4],
    rule: FillRule,
    /// Sorted by first row.
    edges: Vec<FillEdge>,
}

impl RasterPolygon {
    /// Sets up the region bounded by `contours` (closed, fixed-point vertices as [`snap`](crate::raster::snap)
    /// makes them, any orientation) for a `width` x `height` image. None when no centre of
    /// the image can be inside, or when a coordinate exceeds [`MAX_FIXED`].
    #[must_use]
    pub fn new<'c>(
        contours: impl IntoIterator<Item = &'c [I64Vec2]>,
        rule: FillRule,
        face: u32,
        nearness: ScreenPlane,
        width: u32,
        height: u32,
    ) -> Option<Self> {
        let mut edges = Vec::new();
        let (mut minx, mut maxx) = (i64::MAX, i64::MIN);
        for c in contours {
            for (i, &a) in c.iter().enumerate() {
                let b = c[(i + 1) % c.len()];
                let far = |p: I64Vec2| {
                    p.x.unsigned_abs() > MAX_FIXED as u64 || p.y.unsigned_abs() > MAX_FIXED as u64
                };
                if far(a) || far(b) {
                    return None;
                }
                minx = minx.min(a.x);
                maxx = maxx.max(a.x);
                if a.y == b.y {
                    continue;
                }
                let (top, bot, wind) = if a.y < b.y { (a, b, 1) } else { (b, a, -1) };
                // Rows whose centre Y = y ONE + HALF has top.y <= Y < bot.y.
                let first = (top.y - HALF + ONE - 1).div_euclid(ONE).max(0);
                let last =
                    ((bot.y - HALF + ONE - 1).div_euclid(ONE) - 1).min(i64::from(height) - 1);
                if first > last {
                    continue;
                }
                let (dx, dy) = (bot.x - top.x, bot.y - top.y);
                let y_centre = first * ONE + HALF;
                edges.push(FillEdge {
                    y0: first as u32,
                    y1: last as u32,
                    m0: top.x * dy + (y_centre - top.y) * dx - HALF * dy,
                    step: ONE * dx,
                    den: ONE * dy,
                    wind,
                });
            }
        }
        if edges.is_empty() {
            return None;
        }
        edges.sort_by_key(|e| (e.y0, e.y1));
        let y0 = edges.iter().map(|e| e.y0).min()?;
        let y1 = edges.iter().map(|e| e.y1).max()?;
        let x0 = (minx - HALF + ONE - 1).div_euclid(ONE).max(0);
        let x1 = (maxx - HALF).div_euclid(ONE).min(i64::from(width) - 1);
        if x0 > x1 {
            return None;
        }
        Some(Self {
            face,
            nearness,
            bbox: [x0 as u32, y0, x1 as u32, y1],
            rule,
            edges,
        })
    }

    /// The clipped screen polygon `poly` (one contour, its vertices snapped).
    #[must_use]
    pub fn from_screen(poly: &ScreenPolygon, width: u32, height: u32) -> Option<Self> {
        let c: Vec<I64Vec2> = poly.screen.iter().map(|&p| snap_point(p)).collect();
        Self::new(
            [&c[..]],
            FillRule::NonZero,
            poly.face,
            poly.nearness,
            width,
            height,
        )
    }

    /// Calls `f(y, x0, x1)` for every maximal run `x0..=x1` of inside pixels of each row in
    /// `y_lo..y_hi`, rows in order, runs left to right.
    pub fn for_each_span(&self, y_lo: u32, y_hi: u32, mut f: impl FnMut(u32, u32, u32)) {
        let [bx0, by0, bx1, by1] = self.bbox;
        if y_hi == 0 {
            return;
        }
        let ys = by0.max(y_lo);
        let ye = by1.min(y_hi - 1);
        if ys > ye {
            return;
        }
        // The active edge list: (edge, numerator at this row), edges entering in order of
        // their first row, leaving after their last, stepped by a constant per row.
        let mut active: Vec<(usize, i64)> = Vec::with_capacity(8);
        let mut next = 0;
        let mut crossings: Vec<(i64, i8)> = Vec::with_capacity(8);
        for y in ys..=ye {
            while next < self.edges.len() && self.edges[next].y0 <= y {
                let e = &self.edges[next];
                if e.y1 >= y {
                    active.push((next, e.m0 + i64::from(y - e.y0) * e.step));
                }
                next += 1;
            }
            active.retain(|&(i, _)| self.edges[i].y1 >= y);
            crossings.clear();
            for (i, m) in &mut active {
                let e = &self.edges[*i];
                crossings.push((ceil_div(*m, e.den), e.wind));
                *m += e.step;
            }
            crossings.sort_unstable();
            let mut wind = 0i32;
            let mut i = 0;
            while i < crossings.len() {
                let k = crossings[i].0;
                // Every crossing at the same pixel takes effect together.
                while i < crossings.len() && crossings[i].0 == k {
                    wind += i32::from(crossings[i].1);
                    i += 1;
                }
                let inside = match self.rule {
                    FillRule::NonZero => wind != 0,
                    FillRule::EvenOdd => wind % 2 != 0,
                };
                if inside {
                    let end = crossings.get(i).map_or(i64::MAX, |c| c.0);
                    let (a, b) = (k.max(i64::from(bx0)), (end - 1).min(i64::from(bx1)));
                    if a <= b {
                        f(y, a as u32, b as u32);
                    }
                }
            }
        }
    }

    /// Calls `f(x, y)` for every pixel whose centre is inside, for rows `y_lo..y_hi` only,
    /// in row order then x order.
    pub fn for_each_pixel(&self, y_lo: u32, y_hi: u32, mut f: impl FnMut(u32, u32)) {
        self.for_each_span(y_lo, y_hi, |y, a, b| {
            for x in a..=b {
                f(x, y);
            }
        });
    }
}

/// `ceil(a / b)` for `b > 0`.
#[inline]
fn ceil_div(a: i64, b: i64) -> i64 {
    -((-a).div_euclid(b))
}
