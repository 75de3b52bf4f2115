//! Polygon clipping in homogeneous clip space (Sutherland and Hodgman 1974).
//!
//! A clip-space vertex is `(x, y, d, w)`: `x = x_view / hx`, `y = y_view / hy`, `d` the view
//! depth and `w = d` (perspective) or `1` (orthographic). The view volume is
//! `-w <= x <= w`, `-w <= y <= w`, `near <= d <= far`; every bound is linear in the vertex, so
//! clipping interpolates linearly and is exact up to rounding in f64. O(n) per plane for a
//! polygon of n vertices. Ties and degenerate input: a vertex exactly on a plane counts as
//! inside (it is kept, no vertex is created for it); polygons that collapse to fewer than
//! three vertices are dropped. The caller keeps the face id: clipping never changes it.

use glam::DVec4;

/// The six planes of the view volume, as the clip distances of a vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVolume {
    /// Near plane (view depth).
    pub near: f64,
    /// Far plane (view depth).
    pub far: f64,
    /// Clip against the four side planes too (false: only near and far).
    pub sides: bool,
}

impl ClipVolume {
    /// Signed distances of `v` to the planes (>= 0 is inside): right, left, top, bottom, near, far.
    #[must_use]
    pub fn distances(&self, v: DVec4) -> [f64; 6] {
        [
            v.w - v.x,
            v.w + v.x,
            v.w - v.y,
            v.w + v.y,
            v.z - self.near,
            self.far - v.z,
        ]
    }

    fn planes(&self) -> std::ops::Range<usize> {
        if self.sides { 0..6 } else { 4..6 }
    }

    /// Bit `i` set when `v` is outside plane `i`.
    #[must_use]
    pub fn outcode(&self, v: DVec4) -> u8 {
        let d = self.distances(v);
        self.planes()
            .filter(|&i| d[i] < 0.0)
            .fold(0, |acc, i| acc | (1 << i))
    }

    /// Clips the convex or concave polygon `poly` in place (Sutherland–Hodgman keeps the
    /// result's area exactly for convex input; triangles are always convex). `scratch` is a
    /// reusable buffer. Returns false when nothing is left.
    pub fn clip_polygon(&self, poly: &mut Vec<DVec4>, scratch: &mut Vec<DVec4>) -> bool {
        for plane in self.planes() {
            if poly.len() < 3 {
                return false;
            }
            scratch.clear();
            let n = poly.len();
            for i in 0..n {
                let a = poly[i];
                let b = poly[(i + 1) % n];
                let da = self.distances(a)[plane];
                let db = self.distances(b)[plane];
                if da >= 0.0 {
                    scratch.push(a);
                }
                if (da >= 0.0) != (db >= 0.0) {
                    // Interpolate from the inside vertex so the result is symmetric in a, b.
                    let (p, q, dp, dq) = if da >= 0.0 {
                        (a, b, da, db)
                    } else {
                        (b, a, db, da)
                    };
                    let t = dp / (dp - dq);
                    scratch.push(p + (q - p) * t);
                }
            }
            std::mem::swap(poly, scratch);
        }
        poly.len() >= 3
    }
}

/// Reusable buffers for [`View::clip_polygon`](crate::View::clip_polygon).
#[derive(Debug, Default, Clone)]
pub struct ClipScratch {
    pub(crate) poly: Vec<DVec4>,
    pub(crate) tmp: Vec<DVec4>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(poly: &[DVec4]) -> f64 {
        let n = poly.len();
        (0..n)
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                a.x / a.w * (b.y / b.w) - b.x / b.w * (a.y / a.w)
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn near_plane_cuts_a_triangle_into_a_quad() {
        let vol = ClipVolume {
            near: 1.0,
            far: 10.0,
            sides: false,
        };
        // Orthographic-like (w = 1): a triangle from depth 0 to depth 2.
        let mut p = vec![
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(1.0, 0.0, 2.0, 1.0),
            DVec4::new(0.0, 1.0, 2.0, 1.0),
        ];
        let mut s = Vec::new();
        assert!(vol.clip_polygon(&mut p, &mut s));
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|v| v.z >= 1.0));
        assert!((area(&p) - (0.5 - 0.125)).abs() < 1e-12);
    }

    #[test]
    fn fully_outside_is_dropped_and_inside_is_kept() {
        let vol = ClipVolume {
            near: 1.0,
            far: 10.0,
            sides: true,
        };
        let mut s = Vec::new();
        let mut out = vec![
            DVec4::new(0.0, 0.0, 20.0, 20.0),
            DVec4::new(1.0, 0.0, 20.0, 20.0),
            DVec4::new(0.0, 1.0, 20.0, 20.0),
        ];
        assert!(!vol.clip_polygon(&mut out, &mut s));
        let tri = vec![
            DVec4::new(0.0, 0.0, 2.0, 2.0),
            DVec4::new(1.0, 0.0, 2.0, 2.0),
            DVec4::new(0.0, 1.0, 2.0, 2.0),
        ];
        let mut inside = tri.clone();
        assert!(vol.clip_polygon(&mut inside, &mut s));
        assert_eq!(inside, tri);
    }
}
