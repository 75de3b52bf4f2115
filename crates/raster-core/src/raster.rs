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

fn snap(v: f64) -> i64 {
    (v * ONE as f64).round() as i64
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
    let mut p = v.map(|q| [snap(q.x), snap(q.y)]);
    let area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if area == 0 {
        return None;
    }
    if area < 0 {
        p.swap(1, 2);
    }
    // Bounding box of the centres: x + 0.5 in [min, max].
    let minx = p.iter().map(|q| q[0]).min()?;
    let maxx = p.iter().map(|q| q[0]).max()?;
    let miny = p.iter().map(|q| q[1]).min()?;
    let maxy = p.iter().map(|q| q[1]).max()?;
    let lo = |m: i64| (m - HALF + ONE - 1).div_euclid(ONE).max(0);
    let hi = |m: i64, n: u32| (m - HALF).div_euclid(ONE).min(i64::from(n) - 1);
    let (x0, x1, y0, y1) = (lo(minx), hi(maxx, width), lo(miny), hi(maxy, height));
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let cx = x0 * ONE + HALF;
    let cy = y0 * ONE + HALF;
    let mut e0 = [0; 3];
    let mut dx = [0; 3];
    let mut dy = [0; 3];
    for i in 0..3 {
        let a = p[i];
        let b = p[(i + 1) % 3];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        // E(q) = ex (qy - ay) - ey (qx - ax): positive inside (clockwise on screen).
        let e = ex * (cy - a[1]) - ey * (cx - a[0]);
        let top_left = ey < 0 || (ey == 0 && ex > 0);
        e0[i] = if top_left { e } else { e - 1 };
        dx[i] = -ey * ONE;
        dy[i] = ex * ONE;
    }
    Some(RasterTriangle {
        triangle,
        face,
        nearness,
        bbox: [x0 as u32, y0 as u32, x1 as u32, y1 as u32],
        e0,
        dx,
        dy,
    })
}

impl RasterTriangle {
    /// Calls `f(x, y)` for every pixel whose centre is inside, for rows `y_lo..y_hi` only,
    /// in row order then x order.
    #[inline]
    pub fn for_each_pixel(&self, y_lo: u32, y_hi: u32, mut f: impl FnMut(u32, u32)) {
        let [x0, y0, x1, y1] = self.bbox;
        let ys = y0.max(y_lo);
        let ye = y1.min(y_hi.saturating_sub(1));
        if ys > ye {
            return;
        }
        for y in ys..=ye {
            let k = i64::from(y - y0);
            let mut e = [
                self.e0[0] + self.dy[0] * k,
                self.e0[1] + self.dy[1] * k,
                self.e0[2] + self.dy[2] * k,
            ];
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

#[cfg(test)]
mod tests {
    use super::*;

    const FLAT: ScreenPlane = ScreenPlane {
        a: 0.0,
        b: 0.0,
        c: 1.0,
    };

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
}
