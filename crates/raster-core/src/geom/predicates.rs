//! Exact geometric predicates on glam vectors: orientation in 2D and 3D, in-circle, side of
//! a plane through three points, and segment intersection in 2D.
//!
//! The signs are exact for finite f64 input whose intermediate products neither overflow
//! nor underflow (coordinates between about 1e-50 and 1e50 in magnitude, or zero; scene
//! coordinates, f32, always are): Shewchuk's adaptive-precision arithmetic
//! (Shewchuk 1997, "Adaptive precision floating-point arithmetic and fast robust geometric
//! predicates", through the `robust` crate, which spade also uses). The magnitudes are those
//! of the determinants (twice the signed area, six times the signed volume), accurate to
//! rounding when they are far from zero. Cost O(1), a few times a plain determinant when the
//! answer is close to zero. Degenerate input (collinear, coplanar, coincident points) gives
//! exactly 0: callers decide what a tie means for them.

use glam::{DVec2, DVec3};

fn c2(p: DVec2) -> robust::Coord<f64> {
    robust::Coord { x: p.x, y: p.y }
}

fn c3(p: DVec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Twice the signed area of triangle `(a, b, c)`: positive when counter-clockwise in a
/// y-up frame (clockwise on screen, where y grows down), zero when collinear. Exact sign.
#[must_use]
#[inline]
pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// Six times the signed volume of tetrahedron `(a, b, c, d)`, with the sign convention of
/// the right-hand rule: positive when `d` lies on the side of plane `(a, b, c)` that the
/// normal `(b - a) x (c - a)` points to, zero when the four points are coplanar. Exact sign.
/// (Shewchuk's `orient3d` has the opposite sign; this is its negation.)
#[must_use]
#[inline]
pub fn orient3d(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Positive when `d` lies inside the circle through `a, b, c` (counter-clockwise in a y-up
/// frame), negative outside, zero on it. Exact sign.
#[must_use]
#[inline]
pub fn incircle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    robust::incircle(c2(a), c2(b), c2(c), c2(d))
}

/// Which side of something a point is on, decided exactly or with a proven error bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// On the side the normal points to.
    Front,
    /// On the other side.
    Back,
    /// On it (exactly, or too close to tell within the stated error bound).
    On,
}

impl Side {
    /// The side of a signed value: `> 0` front, `< 0` back, `0` on.
    #[must_use]
    #[inline]
    pub fn of(value: f64) -> Side {
        if value > 0.0 {
            Side::Front
        } else if value < 0.0 {
            Side::Back
        } else {
            Side::On
        }
    }
    /// The opposite side.
    #[must_use]
    pub fn flip(self) -> Side {
        match self {
            Side::Front => Side::Back,
            Side::Back => Side::Front,
            Side::On => Side::On,
        }
    }
}

/// The exact side of `p` with respect to the plane through `a, b, c`, oriented by the normal
/// `(b - a) x (c - a)`.
#[must_use]
#[inline]
pub fn side_of_plane(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> Side {
    Side::of(orient3d(a, b, c, p))
}

/// How two closed 2D segments meet ([`segment_intersection`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentIntersection {
    /// They share no point.
    None,
    /// They cross at one point interior to both.
    Proper {
        /// Parameter of the crossing along the first segment, in (0, 1).
        t: f64,
        /// Parameter along the second segment, in (0, 1).
        u: f64,
    },
    /// They share exactly one point that is an endpoint of at least one of them.
    Touching {
        /// Parameter of the point along the first segment, in [0, 1].
        t: f64,
        /// Parameter along the second segment, in [0, 1].
        u: f64,
    },
    /// They are collinear and share a segment (or a single point, when it is collinear
    /// touching end to end): the parameter interval of the overlap along the first segment.
    Collinear {
        /// Start of the overlap along the first segment.
        t0: f64,
        /// End of the overlap along the first segment.
        t1: f64,
    },
}

/// Classifies how segments `p0 p1` and `q0 q1` meet. Which case applies is decided with
/// exact orientation tests; the parameters are then computed in f64 (exact where a point is
/// an endpoint, otherwise to rounding). Zero-length segments are points.
#[must_use]
pub fn segment_intersection(p0: DVec2, p1: DVec2, q0: DVec2, q1: DVec2) -> SegmentIntersection {
    let o1 = Side::of(orient2d(p0, p1, q0));
    let o2 = Side::of(orient2d(p0, p1, q1));
    let o3 = Side::of(orient2d(q0, q1, p0));
    let o4 = Side::of(orient2d(q0, q1, p1));
    if o1 == Side::On && o2 == Side::On && o3 == Side::On && o4 == Side::On {
        return collinear_overlap(p0, p1, q0, q1);
    }
    let opposite = |a: Side, b: Side| a != Side::On && b != Side::On && a != b;
    let straddle_q = opposite(o1, o2) || o1 == Side::On || o2 == Side::On;
    let straddle_p = opposite(o3, o4) || o3 == Side::On || o4 == Side::On;
    if !(straddle_q && straddle_p) {
        return SegmentIntersection::None;
    }
    if opposite(o1, o2) && opposite(o3, o4) {
        let (t, u) = crossing_parameters(p0, p1, q0, q1);
        return SegmentIntersection::Proper {
            t: t.clamp(0.0, 1.0),
            u: u.clamp(0.0, 1.0),
        };
    }
    // An endpoint of one lies on the other (exactly).
    let along = |a: DVec2, b: DVec2, p: DVec2| {
        let d = b - a;
        let l2 = d.length_squared();
        if l2 == 0.0 {
            0.0
        } else {
            ((p - a).dot(d) / l2).clamp(0.0, 1.0)
        }
    };
    let (t, u) = if o1 == Side::On && on_segment(p0, p1, q0) {
        (along(p0, p1, q0), 0.0)
    } else if o2 == Side::On && on_segment(p0, p1, q1) {
        (along(p0, p1, q1), 1.0)
    } else if o3 == Side::On && on_segment(q0, q1, p0) {
        (0.0, along(q0, q1, p0))
    } else if o4 == Side::On && on_segment(q0, q1, p1) {
        (1.0, along(q0, q1, p1))
    } else {
        return SegmentIntersection::None;
    };
    SegmentIntersection::Touching { t, u }
}

/// True when `p`, known to be collinear with `a b`, lies on the closed segment.
fn on_segment(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

fn crossing_parameters(p0: DVec2, p1: DVec2, q0: DVec2, q1: DVec2) -> (f64, f64) {
    let r = p1 - p0;
    let s = q1 - q0;
    let den = r.perp_dot(s);
    let w = q0 - p0;
    (w.perp_dot(s) / den, w.perp_dot(r) / den)
}

fn collinear_overlap(p0: DVec2, p1: DVec2, q0: DVec2, q1: DVec2) -> SegmentIntersection {
    // Points (zero-length segments) first: a point meets what contains it.
    if p0 == p1 {
        let hit = if q0 == q1 {
            p0 == q0
        } else {
            on_segment(q0, q1, p0)
        };
        return if hit {
            SegmentIntersection::Collinear { t0: 0.0, t1: 0.0 }
        } else {
            SegmentIntersection::None
        };
    }
    if q0 == q1 && !on_segment(p0, p1, q0) {
        return SegmentIntersection::None;
    }
    // Project on the dominant axis of the first segment (or of the second when the first is a
    // point); coordinates along one axis order collinear points exactly.
    let d = if p0 != p1 { p1 - p0 } else { q1 - q0 };
    let axis = usize::from(d.y.abs() > d.x.abs());
    let key = |p: DVec2| p[axis];
    let (a0, a1) = (key(p0), key(p1));
    let (b0, b1) = (key(q0).min(key(q1)), key(q0).max(key(q1)));
    let (lo, hi) = (a0.min(a1).max(b0), a0.max(a1).min(b1));
    if lo > hi {
        return SegmentIntersection::None;
    }
    if a0 == a1 {
        return SegmentIntersection::Collinear { t0: 0.0, t1: 0.0 };
    }
    let t = |v: f64| ((v - a0) / (a1 - a0)).clamp(0.0, 1.0);
    let (t0, t1) = (t(lo), t(hi));
    SegmentIntersection::Collinear {
        t0: t0.min(t1),
        t1: t0.max(t1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v2(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn orientation_signs_follow_the_stated_conventions() {
        assert!(orient2d(v2(0.0, 0.0), v2(1.0, 0.0), v2(0.0, 1.0)) > 0.0);
        assert_eq!(orient2d(v2(0.0, 0.0), v2(1.0, 1.0), v2(3.0, 3.0)), 0.0);
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        // Normal (b - a) x (c - a) = +z.
        assert_eq!(side_of_plane(a, b, c, DVec3::Z), Side::Front);
        assert_eq!(side_of_plane(a, b, c, -DVec3::Z), Side::Back);
        assert_eq!(side_of_plane(a, b, c, DVec3::new(5.0, -7.0, 0.0)), Side::On);
        assert!(incircle(v2(0.0, 0.0), v2(1.0, 0.0), v2(0.0, 1.0), v2(0.4, 0.4)) > 0.0);
        assert!(incircle(v2(0.0, 0.0), v2(1.0, 0.0), v2(0.0, 1.0), v2(2.0, 2.0)) < 0.0);
    }

    #[test]
    fn orient2d_is_exact_next_to_a_line() {
        // Points exactly on the line y = x give exactly 0; one ulp above it, always > 0.
        let (a, b) = (v2(0.5, 0.5), v2(12.0, 12.0));
        let mut exact_zero = 0;
        for i in 0..64 {
            let x = 0.5 + f64::from(i) * f64::EPSILON * 8.0;
            let p = v2(x, x);
            if orient2d(a, b, p) == 0.0 {
                exact_zero += 1;
            }
            let q = v2(x, x.next_up());
            assert!(orient2d(a, b, q) > 0.0, "{q:?} is above the line");
        }
        assert_eq!(exact_zero, 64);
    }

    #[test]
    fn segment_cases() {
        let check = |p0, p1, q0, q1, want: &str| {
            let got = segment_intersection(p0, p1, q0, q1);
            let kind = match got {
                SegmentIntersection::None => "none",
                SegmentIntersection::Proper { .. } => "proper",
                SegmentIntersection::Touching { .. } => "touching",
                SegmentIntersection::Collinear { .. } => "collinear",
            };
            assert_eq!(kind, want, "{p0:?} {p1:?} / {q0:?} {q1:?}: {got:?}");
            got
        };
        let g = check(
            v2(0.0, 0.0),
            v2(2.0, 2.0),
            v2(0.0, 2.0),
            v2(2.0, 0.0),
            "proper",
        );
        assert_eq!(g, SegmentIntersection::Proper { t: 0.5, u: 0.5 });
        check(
            v2(0.0, 0.0),
            v2(1.0, 0.0),
            v2(0.0, 1.0),
            v2(1.0, 1.0),
            "none",
        );
        let g = check(
            v2(0.0, 0.0),
            v2(2.0, 0.0),
            v2(1.0, 0.0),
            v2(1.0, 3.0),
            "touching",
        );
        assert_eq!(g, SegmentIntersection::Touching { t: 0.5, u: 0.0 });
        let g = check(
            v2(0.0, 0.0),
            v2(4.0, 0.0),
            v2(3.0, 0.0),
            v2(6.0, 0.0),
            "collinear",
        );
        assert_eq!(g, SegmentIntersection::Collinear { t0: 0.75, t1: 1.0 });
        check(
            v2(0.0, 0.0),
            v2(1.0, 0.0),
            v2(2.0, 0.0),
            v2(3.0, 0.0),
            "none",
        );
        // Points: the same point meets, two distinct points on one vertical line do not.
        check(
            v2(1.0, 2.0),
            v2(1.0, 2.0),
            v2(1.0, 2.0),
            v2(1.0, 2.0),
            "collinear",
        );
        check(
            v2(1.0, 2.0),
            v2(1.0, 2.0),
            v2(1.0, 5.0),
            v2(1.0, 5.0),
            "none",
        );
        check(
            v2(1.0, 2.0),
            v2(1.0, 2.0),
            v2(1.0, 0.0),
            v2(1.0, 5.0),
            "collinear",
        );
        // Parallel but not collinear.
        check(
            v2(0.0, 0.0),
            v2(1.0, 1.0),
            v2(0.0, 1e-300),
            v2(1.0, 1.0f64.next_up()),
            "none",
        );
    }
}
