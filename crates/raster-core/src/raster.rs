//! Scan conversion of triangles with fixed-point edge functions and the top-left rule
//! (Pineda 1988; the tie rule of Direct3D and OpenGL, here in image coordinates, y down).
//!
//! Vertices are snapped to [`SUBPIXEL_BITS`] = 14 bits (1/16384 pixel), far inside the 1e-3
//! pixel tie band. Edge functions are evaluated exactly in i64 at pixel centres: with at most
//! [`crate::MAX_DIMENSION`] pixels a side the largest value is below 2^60. Cost: O(1) setup
//! plus O(bounding box) per triangle. Ties: a centre exactly on an edge is inside only if that
//! edge is a top edge (horizontal, interior below) or a left edge, so triangles sharing an
//! edge cover each centre on it once. Degenerate input: triangles with zero snapped area, or
//! no pixel centre inside their bounding box, give no setup ([`setup_triangle`] returns None).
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

use glam::{DVec2, I64Vec2};

/// Sub-pixel precision of snapped vertices, in bits.
pub const SUBPIXEL_BITS: u32 = 14;
const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;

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

/// A triangle ready for scan conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterTriangle {
    /// Index of the scene triangle it came from.
    pub triangle: u32,
    /// Face id.
    pub face: u32,
    /// Nearness plane: larger is nearer (see [`crate::View::nearness_range`]).
    pub nearness: ScreenPlane,
    /// Inclusive pixel bounds `x0, y0, x1, y1` of centres that can be inside.
    pub bbox: [u32; 4],
    // Edge i: value at the centre of pixel (bbox x0, y) is e0[i] + dy[i] * (y - y0); step dx[i] per pixel.
    e0: [i64; 3],
    dx: [i64; 3],
    dy: [i64; 3],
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

/// Builds the setup of a screen-space triangle (pixel coordinates, y down). Either winding.
#[must_use]
pub fn setup_triangle(
    v: [DVec2; 3],
    nearness: ScreenPlane,
    triangle: u32,
    face: u32,
    width: u32,
    height: u32,
) -> Option<RasterTriangle> {
    let s = SnappedTriangle::new(v.map(|q| [snap(q.x), snap(q.y)]), width, height).ok()?;
    Some(s.setup(nearness, triangle, face))
}

/// Why a snapped triangle has no setup ([`SnappedTriangle::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NoCentres {
    /// Zero area after snapping.
    ZeroArea,
    /// No pixel centre of the image lies in its bounding box.
    Empty,
}

/// A triangle on the fixed-point grid, wound clockwise on screen (interior where every edge
/// function is `>= 0`), with the inclusive pixel bounds of the centres that can be inside:
/// the part of a setup that needs no nearness, so that triangles covering no centre are
/// rejected before any other work (the dense-mesh fast path of [`crate::View`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SnappedTriangle {
    p: [[i64; 2]; 3],
    /// Inclusive pixel bounds `x0, y0, x1, y1` of the centres that can be inside.
    pub bbox: [u32; 4],
}

impl SnappedTriangle {
    /// Orients and bounds snapped vertices `p` ([`snap`]) in a `width` x `height` image.
    ///
    /// # Errors
    /// [`NoCentres::ZeroArea`] for zero snapped area, [`NoCentres::Empty`] when no pixel
    /// centre lies in the bounding box.
    #[inline]
    pub fn new(mut p: [[i64; 2]; 3], width: u32, height: u32) -> Result<Self, NoCentres> {
        let area =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if area == 0 {
            return Err(NoCentres::ZeroArea);
        }
        if area < 0 {
            p.swap(1, 2);
        }
        // Bounding box of the centres: x + 0.5 in [min, max].
        let minx = p[0][0].min(p[1][0]).min(p[2][0]);
        let maxx = p[0][0].max(p[1][0]).max(p[2][0]);
        let miny = p[0][1].min(p[1][1]).min(p[2][1]);
        let maxy = p[0][1].max(p[1][1]).max(p[2][1]);
        let lo = |m: i64| (m - HALF + ONE - 1).div_euclid(ONE).max(0);
        let hi = |m: i64, n: u32| (m - HALF).div_euclid(ONE).min(i64::from(n) - 1);
        let (x0, x1, y0, y1) = (lo(minx), hi(maxx, width), lo(miny), hi(maxy, height));
        if x0 > x1 || y0 > y1 {
            return Err(NoCentres::Empty);
        }
        Ok(Self {
            p,
            bbox: [x0 as u32, y0 as u32, x1 as u32, y1 as u32],
        })
    }

    /// Number of pixel centres in the bounding box.
    #[must_use]
    #[inline]
    pub fn bbox_pixels(&self) -> u64 {
        let [x0, y0, x1, y1] = self.bbox;
        u64::from(x1 - x0 + 1) * u64::from(y1 - y0 + 1)
    }

    /// Is the centre of pixel `(x, y)` inside (top-left rule)? The same answer as the
    /// setup's edge functions give, evaluated directly.
    #[must_use]
    #[inline]
    pub fn covers(&self, x: u32, y: u32) -> bool {
        let (cx, cy) = (i64::from(x) * ONE + HALF, i64::from(y) * ONE + HALF);
        (self.edge(0, cx, cy).0 | self.edge(1, cx, cy).0 | self.edge(2, cx, cy).0) >= 0
    }

    /// Edge `i` at the fixed-point point `(cx, cy)`: its value `E(q) = ex (qy - ay) - ey (qx -
    /// ax)` (positive inside, clockwise on screen) less 1 unless it is a top or left edge, so
    /// that `>= 0` means inside by the top-left rule; and its direction `(ex, ey)`.
    #[inline]
    fn edge(&self, i: usize, cx: i64, cy: i64) -> (i64, i64, i64) {
        let a = self.p[i];
        let b = self.p[(i + 1) % 3];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let e = ex * (cy - a[1]) - ey * (cx - a[0]);
        let top_left = ey < 0 || (ey == 0 && ex > 0);
        (if top_left { e } else { e - 1 }, ex, ey)
    }

    /// The full setup for scan conversion.
    #[must_use]
    #[inline]
    pub fn setup(&self, nearness: ScreenPlane, triangle: u32, face: u32) -> RasterTriangle {
        let [x0, y0, _, _] = self.bbox;
        let cx = i64::from(x0) * ONE + HALF;
        let cy = i64::from(y0) * ONE + HALF;
        let mut e0 = [0; 3];
        let mut dx = [0; 3];
        let mut dy = [0; 3];
        for i in 0..3 {
            let (e, ex, ey) = self.edge(i, cx, cy);
            e0[i] = e;
            dx[i] = -ey * ONE;
            dy[i] = ex * ONE;
        }
        RasterTriangle {
            triangle,
            face,
            nearness,
            bbox: self.bbox,
            e0,
            dx,
            dy,
        }
    }
}

/// How a triangle covers a rectangle of pixel centres ([`RasterTriangle::cover_rect`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RectCover {
    /// Every centre of the rectangle is inside.
    All,
    /// No centre is inside (shown by one edge, or the bounding box).
    None,
    /// Perhaps some: neither of the above could be shown.
    Some,
}

impl RasterTriangle {
    /// The three edge functions at the centre of pixel `(bbox x0, y)`.
    #[inline]
    fn edges_at_row(&self, y: u32) -> [i64; 3] {
        let k = i64::from(y) - i64::from(self.bbox[1]);
        [
            self.e0[0] + self.dy[0] * k,
            self.e0[1] + self.dy[1] * k,
            self.e0[2] + self.dy[2] * k,
        ]
    }

    /// Edge function `i` at the centre of pixel `(x, y)` (inside when every one is `>= 0`).
    #[inline]
    fn edge_at(&self, i: usize, x: u32, y: u32) -> i64 {
        self.e0[i]
            + self.dy[i] * (i64::from(y) - i64::from(self.bbox[1]))
            + self.dx[i] * (i64::from(x) - i64::from(self.bbox[0]))
    }

    /// The pixels of row `y` whose centres are inside: one run `x0..=x1` (a triangle is
    /// convex), exactly those [`RasterTriangle::for_each_pixel`] visits; None when there are
    /// none.
    #[must_use]
    #[inline]
    pub fn row_span(&self, y: u32) -> Option<(u32, u32)> {
        let [bx0, by0, bx1, by1] = self.bbox;
        if y < by0 || y > by1 {
            return None;
        }
        let e = self.edges_at_row(y);
        if bx1 - bx0 < 16 {
            // Narrow: walk the centres, as the pixel loop does (cheaper than dividing).
            let mut v = e;
            let mut first = None;
            for x in bx0..=bx1 {
                if (v[0] | v[1] | v[2]) >= 0 {
                    first.get_or_insert(x);
                } else if let Some(f) = first {
                    return Some((f, x - 1));
                }
                v[0] += self.dx[0];
                v[1] += self.dx[1];
                v[2] += self.dx[2];
            }
            return first.map(|f| (f, bx1));
        }
        let (mut lo, mut hi) = (i64::from(bx0), i64::from(bx1));
        for i in 0..3 {
            // Value at x: e + dx (x - bx0) >= 0.
            let (e, dx) = (e[i], self.dx[i]);
            if dx == 0 {
                if e < 0 {
                    return None;
                }
            } else if dx > 0 {
                lo = lo.max(
                    i64::from(bx0) + (-e).div_euclid(dx) + i64::from((-e).rem_euclid(dx) != 0),
                );
            } else {
                hi = hi.min(i64::from(bx0) + e.div_euclid(-dx));
            }
        }
        (lo <= hi).then_some((lo as u32, hi as u32))
    }

    /// How the triangle covers the centres of pixels `x0..=x1` x `y0..=y1`: decided exactly
    /// from the edge functions at the four corner centres (each is affine, so its extremes
    /// over the rectangle are at corners).
    #[must_use]
    pub fn cover_rect(&self, x0: u32, y0: u32, x1: u32, y1: u32) -> RectCover {
        let [bx0, by0, bx1, by1] = self.bbox;
        if x1 < bx0 || x0 > bx1 || y1 < by0 || y0 > by1 {
            return RectCover::None;
        }
        let mut all = true;
        for i in 0..3 {
            let c = [
                self.edge_at(i, x0, y0),
                self.edge_at(i, x1, y0),
                self.edge_at(i, x0, y1),
                self.edge_at(i, x1, y1),
            ];
            if c.iter().all(|&v| v < 0) {
                return RectCover::None;
            }
            all &= c.iter().all(|&v| v >= 0);
        }
        if all { RectCover::All } else { RectCover::Some }
    }

    /// Calls `f(y, x0, x1)` for every row `y` of `y_lo..y_hi` with centres inside, `x0..=x1`
    /// being exactly the pixels [`RasterTriangle::for_each_pixel`] visits in that row. Narrow
    /// triangles are walked without branches on the edge values (the covered run's ends are
    /// kept with conditional moves), wide ones divide as [`RasterTriangle::row_span`] does.
    #[inline]
    pub fn for_each_span(&self, y_lo: u32, y_hi: u32, mut f: impl FnMut(u32, u32, u32)) {
        let [bx0, by0, bx1, by1] = self.bbox;
        if y_hi == 0 {
            return;
        }
        let (ys, ye) = (by0.max(y_lo), by1.min(y_hi - 1));
        if ys > ye {
            return;
        }
        if bx1 - bx0 >= 16 {
            for y in ys..=ye {
                if let Some((x0, x1)) = self.row_span(y) {
                    f(y, x0, x1);
                }
            }
            return;
        }
        let mut e = self.edges_at_row(ys);
        for y in ys..=ye {
            let mut v = e;
            let (mut lo, mut hi) = (u32::MAX, 0u32);
            for x in bx0..=bx1 {
                let inside = (v[0] | v[1] | v[2]) >= 0;
                lo = if inside { lo.min(x) } else { lo };
                hi = if inside { x } else { hi };
                v[0] += self.dx[0];
                v[1] += self.dx[1];
                v[2] += self.dx[2];
            }
            if lo <= hi {
                f(y, lo, hi);
            }
            e[0] += self.dy[0];
            e[1] += self.dy[1];
            e[2] += self.dy[2];
        }
    }

    /// Calls `f(x, y)` for every pixel whose centre is inside, for rows `y_lo..y_hi` only,
    /// in row order then x order.
    #[inline]
    pub fn for_each_pixel(&self, y_lo: u32, y_hi: u32, mut f: impl FnMut(u32, u32)) {
        let [x0, y0, x1, y1] = self.bbox;
        if y_hi == 0 {
            return;
        }
        let ys = y0.max(y_lo);
        let ye = y1.min(y_hi - 1);
        if ys > ye {
            return;
        }
        for y in ys..=ye {
            let mut e = self.edges_at_row(y);
            for x in x0..=x1 {
                if (e[0] | e[1] | e[2]) >= 0 {
                    f(x, y);
                }
                e[0] += self.dx[0];
                e[1] += self.dx[1];
                e[2] += self.dx[2];
            }
        }
    }
}

/// Largest fixed-point coordinate magnitude [`RasterPolygon`] accepts (2^30: 65536 pixels,
/// four times the largest image side), so that its exact i64 arithmetic cannot overflow.
pub const MAX_FIXED: i64 = 1 << 30;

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
/// snapping rules as [`RasterTriangle`] (see the module doc).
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
    /// Sets up the region bounded by `contours` (closed, fixed-point vertices as [`snap`]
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
    pub fn from_screen(
        poly: &crate::polygon::ScreenPolygon,
        width: u32,
        height: u32,
    ) -> Option<Self> {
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

#[cfg(test)]
mod tests {
    use super::*;

    const FLAT: ScreenPlane = ScreenPlane {
        a: 0.0,
        b: 0.0,
        c: 1.0,
    };

    /// The direct centre test of small triangles, the span walk and the pixel walk cover the
    /// same centres, for triangles from sub-pixel to wide, with vertices on the grid (edges
    /// through centres) or anywhere.
    #[test]
    fn covers_spans_and_pixels_agree() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for round in 0..3000 {
            let size = [0.7, 2.0, 6.0, 40.0][round % 4];
            let c = DVec2::new(rng.random_range(0.0..32.0), rng.random_range(0.0..24.0));
            let v: [DVec2; 3] = std::array::from_fn(|_| {
                let p =
                    c + DVec2::new(rng.random_range(-size..size), rng.random_range(-size..size));
                if round % 3 == 0 {
                    (p * 2.0).round() / 2.0
                } else {
                    p
                }
            });
            let p = v.map(|q| [snap(q.x), snap(q.y)]);
            let Ok(s) = SnappedTriangle::new(p, 32, 24) else {
                assert!(setup_triangle(v, FLAT, 0, 0, 32, 24).is_none());
                continue;
            };
            let t = s.setup(FLAT, 0, 0);
            let mut pixels = Vec::new();
            t.for_each_pixel(0, 24, |x, y| pixels.push((x, y)));
            let [x0, y0, x1, y1] = s.bbox;
            let direct: Vec<(u32, u32)> = (y0..=y1)
                .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
                .filter(|&(x, y)| s.covers(x, y))
                .collect();
            assert_eq!(direct, pixels, "{v:?}");
            let mut spans = Vec::new();
            t.for_each_span(0, 24, |y, a, b| spans.extend((a..=b).map(|x| (x, y))));
            assert_eq!(spans, pixels, "{v:?}");
        }
    }

    fn covered(v: [DVec2; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        if let Some(t) = setup_triangle(v, FLAT, 0, 0, w, h) {
            t.for_each_pixel(0, h, |x, y| out.push((x, y)));
        }
        out
    }

    #[test]
    fn shared_edge_through_centres_is_covered_once() {
        // A 4x4 square split along its diagonal, which passes through pixel centres.
        let a = DVec2::new(0.5, 0.5);
        let b = DVec2::new(3.5, 0.5);
        let c = DVec2::new(3.5, 3.5);
        let d = DVec2::new(0.5, 3.5);
        let mut count = [[0u8; 4]; 4];
        for t in [[a, b, c], [a, c, d]] {
            for (x, y) in covered(t, 4, 4) {
                count[y as usize][x as usize] += 1;
            }
        }
        // Centres strictly inside or on top/left edges: every centre of the square
        // except those on its bottom and right edges.
        for y in 0..4 {
            for x in 0..4 {
                let want = u8::from(x < 3 && y < 3);
                assert_eq!(count[y][x], want, "pixel {x},{y}");
            }
        }
    }

    #[test]
    fn winding_does_not_matter_and_zero_area_is_skipped() {
        let v = [
            DVec2::new(0.2, 0.1),
            DVec2::new(7.9, 1.3),
            DVec2::new(3.3, 6.6),
        ];
        let mut cw = covered(v, 8, 8);
        let mut ccw = covered([v[0], v[2], v[1]], 8, 8);
        cw.sort_unstable();
        ccw.sort_unstable();
        assert_eq!(cw, ccw);
        assert!(!cw.is_empty());
        let line = [
            DVec2::new(0.0, 0.0),
            DVec2::new(4.0, 4.0),
            DVec2::new(8.0, 8.0),
        ];
        assert!(setup_triangle(line, FLAT, 0, 0, 8, 8).is_none());
    }

    #[test]
    fn coverage_matches_exact_point_in_triangle() {
        // Vertices already on the 14-bit grid, so snapping is exact.
        let q = |x: f64, y: f64| DVec2::new(x, y);
        let v = [q(0.25, 0.75), q(9.5, 2.125), q(4.0625, 8.8125)];
        let got = covered(v, 10, 10);
        let e =
            |a: DVec2, b: DVec2, p: DVec2| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        for y in 0..10 {
            for x in 0..10 {
                let p = q(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let inside =
                    e(v[0], v[1], p) > 0.0 && e(v[1], v[2], p) > 0.0 && e(v[2], v[0], p) > 0.0;
                assert_eq!(got.contains(&(x, y)), inside, "pixel {x},{y}");
            }
        }
    }

    fn fill(contours: &[Vec<I64Vec2>], rule: FillRule, w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        if let Some(p) = RasterPolygon::new(contours.iter().map(|c| &c[..]), rule, 0, FLAT, w, h) {
            p.for_each_pixel(0, h, |x, y| out.push((x, y)));
        }
        out
    }

    #[test]
    fn polygon_fill_equals_triangle_coverage() {
        // Random triangles, some with vertices on pixel centres and edges through them.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as f64 / f64::from(1u32 << 31)
        };
        for case in 0..400 {
            let v: [DVec2; 3] = std::array::from_fn(|_| {
                let (x, y) = (next() * 20.0 - 2.0, next() * 20.0 - 2.0);
                if case % 3 == 0 {
                    DVec2::new(x.round() + 0.5, y.round() + 0.5)
                } else {
                    DVec2::new(x, y)
                }
            });
            let mut a = covered(v, 16, 16);
            let c = vec![v.map(snap_point).to_vec()];
            let mut b = fill(&c, FillRule::NonZero, 16, 16);
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "case {case}: {v:?}");
        }
    }

    #[test]
    fn polygon_pieces_cover_each_centre_once() {
        // A square split into a fan of 4 triangles and into 2 quads along a line through
        // centres: each centre of the square once, by either partition.
        let q = |x: f64, y: f64| snap_point(DVec2::new(x, y));
        let square = vec![q(0.5, 0.5), q(8.5, 0.5), q(8.5, 8.5), q(0.5, 8.5)];
        let whole = fill(&[square], FillRule::NonZero, 10, 10);
        let c = q(4.5, 3.5);
        let corners = [q(0.5, 0.5), q(8.5, 0.5), q(8.5, 8.5), q(0.5, 8.5)];
        let mut pieces = Vec::new();
        for i in 0..4 {
            pieces.extend(fill(
                &[vec![corners[i], corners[(i + 1) % 4], c]],
                FillRule::NonZero,
                10,
                10,
            ));
        }
        pieces.sort_unstable();
        let mut w = whole.clone();
        w.sort_unstable();
        assert_eq!(pieces, w);
        assert_eq!(whole.len(), 64);
    }

    #[test]
    fn row_spans_and_rect_covers_agree_with_the_pixels() {
        let mut seed = 99u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as f64 / f64::from(1u32 << 31)
        };
        for case in 0..300 {
            let v: [DVec2; 3] = std::array::from_fn(|_| {
                let (x, y) = (next() * 60.0 - 10.0, next() * 24.0 - 4.0);
                if case % 3 == 0 {
                    DVec2::new(x.round() + 0.5, y.round() + 0.5)
                } else {
                    DVec2::new(x, y)
                }
            });
            let Some(t) = setup_triangle(v, FLAT, 0, 0, 40, 16) else {
                continue;
            };
            let mut inside = [[false; 40]; 16];
            t.for_each_pixel(0, 16, |x, y| inside[y as usize][x as usize] = true);
            for y in 0..16u32 {
                let want: Vec<u32> = (0..40)
                    .filter(|&x| inside[y as usize][x as usize])
                    .collect();
                let got: Vec<u32> = t.row_span(y).map_or(Vec::new(), |(a, b)| (a..=b).collect());
                assert_eq!(got, want, "case {case} row {y}");
            }
            for (x0, y0, x1, y1) in [(0, 0, 15, 15), (2, 3, 5, 9), (7, 7, 7, 7), (0, 8, 15, 15)] {
                let n = (y0..=y1)
                    .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
                    .filter(|&(x, y)| inside[y as usize][x as usize])
                    .count();
                let total = ((x1 - x0 + 1) * (y1 - y0 + 1)) as usize;
                match t.cover_rect(x0, y0, x1, y1) {
                    RectCover::All => assert_eq!(n, total, "case {case}"),
                    RectCover::None => assert_eq!(n, 0, "case {case}"),
                    RectCover::Some => {}
                }
            }
        }
    }

    #[test]
    fn empty_row_ranges_draw_nothing() {
        let v = [
            DVec2::new(0.2, 0.1),
            DVec2::new(7.9, 1.3),
            DVec2::new(3.3, 6.6),
        ];
        let t = setup_triangle(v, FLAT, 0, 0, 8, 8).unwrap();
        let mut n = 0;
        t.for_each_pixel(0, 0, |_, _| n += 1);
        let p =
            RasterPolygon::new([&v.map(snap_point)[..]], FillRule::NonZero, 0, FLAT, 8, 8).unwrap();
        p.for_each_pixel(0, 0, |_, _| n += 1);
        p.for_each_pixel(3, 3, |_, _| n += 1);
        assert_eq!(n, 0);
    }

    #[test]
    fn holes_by_either_rule() {
        let q = |x: i64, y: i64| I64Vec2::new(x * ONE, y * ONE);
        let outer = vec![q(0, 0), q(10, 0), q(10, 10), q(0, 10)];
        let hole_same = vec![q(3, 3), q(7, 3), q(7, 7), q(3, 7)];
        let hole_rev: Vec<I64Vec2> = hole_same.iter().rev().copied().collect();
        let ring = 100 - 16;
        assert_eq!(
            fill(
                &[outer.clone(), hole_rev.clone()],
                FillRule::NonZero,
                12,
                12
            )
            .len(),
            ring
        );
        assert_eq!(
            fill(
                &[outer.clone(), hole_same.clone()],
                FillRule::EvenOdd,
                12,
                12
            )
            .len(),
            ring
        );
        // Same orientation, non-zero: the hole is filled.
        assert_eq!(
            fill(&[outer, hole_same], FillRule::NonZero, 12, 12).len(),
            100
        );
        // Too large coordinates are refused.
        let huge = [q(0, 0), I64Vec2::new(MAX_FIXED + 1, 0), q(0, 10)];
        assert!(RasterPolygon::new([&huge[..]], FillRule::NonZero, 0, FLAT, 12, 12).is_none());
    }
}
