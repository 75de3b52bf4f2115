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

use glam::DVec2;

use crate::raster::fixed::{HALF, ONE, ScreenPlane, snap};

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
    /// from the edge functions at the corner centres (each is affine, so its extremes over
    /// the rectangle are at the corners its steps point to and away from).
    #[must_use]
    pub fn cover_rect(&self, x0: u32, y0: u32, x1: u32, y1: u32) -> RectCover {
        let [bx0, by0, bx1, by1] = self.bbox;
        if x1 < bx0 || x0 > bx1 || y1 < by0 || y0 > by1 {
            return RectCover::None;
        }
        // Each edge function is affine, so over the rectangle it is largest at the corner its
        // steps point to and smallest at the opposite one: two evaluations an edge, not four.
        // One centre (most areas of a fine subdivision): one evaluation an edge.
        if x0 == x1 && y0 == y1 {
            return if (0..3).all(|i| self.edge_at(i, x0, y0) >= 0) {
                RectCover::All
            } else {
                RectCover::None
            };
        }
        let mut all = true;
        for i in 0..3 {
            let (xa, xb) = if self.dx[i] >= 0 { (x1, x0) } else { (x0, x1) };
            let (ya, yb) = if self.dy[i] >= 0 { (y1, y0) } else { (y0, y1) };
            if self.edge_at(i, xa, ya) < 0 {
                return RectCover::None;
            }
            all &= self.edge_at(i, xb, yb) >= 0;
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
