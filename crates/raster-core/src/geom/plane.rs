//! Planes with error bounds and exact side-of-plane classification.
//!
//! A [`Plane`] is the plane through a polygon's anchor: the fan triangle of largest area
//! facing along its Newell normal (Sutherland, Sproull and Schumacker 1974), normalised, in
//! f64, with a bound on its coefficients' error. [`Plane::side`] is exact against the
//! anchor's plane: a floating-point filter decides the easy cases with a proven bound
//! ([`Plane::distance_error`], pbrt's `gamma(n)` analysis), the sign of Shewchuk's
//! `orient3d` ([`crate::geom::predicates`]) the rest. Its [`Plane::thickness`] says how far the
//! polygon's own vertices lie from it: zero for triangles, rounding for planar faces, the
//! non-planarity for the rest. O(n) to build for a polygon of n vertices, O(1) per side
//! test. Degenerate input: a polygon whose Newell normal is zero has no plane (`None`).

use glam::DVec3;

use crate::geom::predicates::{Side, orient3d};
use crate::geom::triangulate::newell_normal;
use crate::numeric::gamma;

/// An oriented plane `normal . p + offset = 0` in view space, with the error bounds of its
/// coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal of the anchor (pointing like the Newell normal: the polygon is
    /// counter-clockwise seen from the side it points to).
    pub normal: DVec3,
    /// `-normal . anchor[0]`.
    pub offset: f64,
    /// Three vertices of the polygon spanning the plane, wound like it: [`Plane::side`] is
    /// exact against the plane through them.
    pub anchor: [DVec3; 3],
    /// Largest distance of the polygon's vertices from the plane, plus the bound on
    /// computing it: the rounding bound alone for triangles and exactly planar polygons, the
    /// non-planarity for the rest.
    pub thickness: f64,
    /// Bound on the error of each coefficient of `normal` against the exact unit normal of
    /// the anchor's plane.
    pub normal_error: f64,
}

impl Plane {
    /// The plane of polygon `points` (3 or more vertices): the plane through its anchor, the
    /// fan triangle of largest area facing along the polygon's Newell normal. None when the
    /// Newell normal is zero (collinear or coincident vertices) or not finite.
    #[must_use]
    pub fn from_points(points: &[DVec3]) -> Option<Plane> {
        if points.len() < 3 {
            return None;
        }
        let newell = newell_normal(points);
        if !(newell.length_squared() > 0.0 && newell.is_finite()) {
            return None;
        }
        let mut best = (0.0, DVec3::ZERO, 0);
        for i in 1..points.len() - 1 {
            let c = (points[i] - points[0]).cross(points[i + 1] - points[0]);
            let a = c.dot(newell);
            if a > best.0 {
                best = (a, c, i);
            }
        }
        let (_, cross, i) = best;
        let len = cross.length();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let anchor = [points[0], points[i], points[i + 1]];
        let normal = cross / len;
        let offset = -normal.dot(anchor[0]);
        // Each coefficient of the cross product is off by at most gamma(4) |u| |v| (the
        // subtractions and the two products), and normalising adds gamma(3): relative to the
        // unit normal that is gamma(4) |u| |v| / |u x v| + gamma(3) <= gamma(12) cond.
        let (u, v) = (anchor[1] - anchor[0], anchor[2] - anchor[0]);
        let cond = (u.length() * v.length() / len).max(1.0);
        let mut plane = Plane {
            normal,
            offset,
            anchor,
            thickness: 0.0,
            normal_error: gamma(12) * cond,
        };
        plane.thickness = points
            .iter()
            .map(|&p| plane.distance(p).abs() + plane.distance_error(p))
            .fold(0.0, f64::max);
        Some(plane)
    }

    /// Signed distance of `p` (positive on the side the normal points to), in f64.
    #[must_use]
    #[inline]
    pub fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p) + self.offset
    }

    /// A bound on `|distance(p) - d|`, where `d` is the exact signed distance of `p` from
    /// the plane through [`Plane::anchor`]: the normal's error times the distance from the
    /// anchor, plus the rounding of the offset and of the dot product (`gamma(4)` each).
    #[must_use]
    #[inline]
    pub fn distance_error(&self, p: DVec3) -> f64 {
        let n = self.normal;
        let a = self.anchor[0];
        let dot = (n.x * p.x).abs() + (n.y * p.y).abs() + (n.z * p.z).abs() + self.offset.abs();
        let off = (n.x * a.x).abs() + (n.y * a.y).abs() + (n.z * a.z).abs();
        let r = (p - a).abs();
        gamma(4) * (dot + off) + self.normal_error * (r.x + r.y + r.z) * (1.0 + gamma(4))
    }

    /// An upper bound of [`Plane::distance_error`] over the box `lo..=hi`: one number per
    /// plane and box, so that a point whose distance exceeds it needs no bound of its own
    /// (the fast path of classifying many points).
    #[must_use]
    pub fn distance_error_bound(&self, lo: DVec3, hi: DVec3) -> f64 {
        let n = self.normal.abs();
        let a = self.anchor[0];
        let p = lo.abs().max(hi.abs());
        let dot = n.dot(p) + self.offset.abs();
        let off = n.dot(a.abs());
        let r = (lo - a).abs().max((hi - a).abs());
        (gamma(4) * (dot + off) + self.normal_error * (r.x + r.y + r.z) * (1.0 + gamma(4)))
            * (1.0 + gamma(8))
    }

    /// The exact side of `p` against the plane through the anchor: decided by the
    /// floating-point distance where it exceeds its error bound, by `orient3d` otherwise.
    #[must_use]
    #[inline]
    pub fn side(&self, p: DVec3) -> Side {
        let d = self.distance(p);
        let e = self.distance_error(p);
        if d > e {
            Side::Front
        } else if d < -e {
            Side::Back
        } else {
            Side::of(orient3d(self.anchor[0], self.anchor[1], self.anchor[2], p))
        }
    }

    /// The side of `p` with a slack: `On` where the distance is within its error bound plus
    /// `slack`, the floating-point sign outside that band (where it is exact). For vertices
    /// made by splitting, whose rounding (a few ulps of the coordinates they were computed
    /// from) would otherwise put them a hair off the plane that made them, so that a piece
    /// never spans the plane it was cut by.
    #[must_use]
    #[inline]
    pub fn side_within(&self, p: DVec3, slack: f64) -> Side {
        let d = self.distance(p);
        let e = self.distance_error(p) + slack;
        if d > e {
            Side::Front
        } else if d < -e {
            Side::Back
        } else {
            Side::On
        }
    }

    /// The plane `p[axis] = value` (axis 0, 1, 2 for x, y, z), its normal along `+axis`;
    /// exact (its anchor is three representable points on it).
    #[must_use]
    pub fn axis(axis: usize, value: f64) -> Plane {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut a = DVec3::ZERO;
        a[axis] = value;
        let mut b = a;
        b[u] = 1.0;
        let mut c = a;
        c[v] = 1.0;
        let mut normal = DVec3::ZERO;
        normal[axis] = 1.0;
        Plane {
            normal,
            offset: -value,
            anchor: [a, b, c],
            thickness: 0.0,
            normal_error: 0.0,
        }
    }

    /// The same plane, facing the other way.
    #[must_use]
    pub fn flipped(&self) -> Plane {
        Plane {
            normal: -self.normal,
            offset: -self.offset,
            anchor: [self.anchor[0], self.anchor[2], self.anchor[1]],
            ..*self
        }
    }
}
