//! Bounding volumes and their overlap tests, the seed's efficiency tool for visibility: one-,
//! two- and three-dimensional boxes ([`Interval`], [`Rect`], [`Aabb`]), polyhedral k-DOPs
//! (the 8-DOP of points in the plane, [`Dop8`], and the 14-DOP in space, [`Dop14`]: slabs
//! along the axes and the diagonals, Kay and Kajiya 1986), and spheres ([`Sphere`], Ritter
//! 1990). The criterion is the seed's: volumes that do not overlap hold objects that do not
//! intersect; volumes that overlap say nothing, and the objects are then tested exactly.
//!
//! Every test is conservative: bounds are built from the points with comparisons only (boxes,
//! DOPs) or widened by a bound on their rounding (spheres, the diagonal slabs), so "disjoint"
//! is never said of overlapping point sets. Touching volumes overlap. O(n) to build from n
//! points, O(1) (O(k) for a k-DOP) to test.

use glam::{DVec2, DVec3};

use crate::numeric::gamma;

/// A closed interval `[lo, hi]` (empty when `lo > hi`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// The empty interval.
    pub const EMPTY: Interval = Interval {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    /// The smallest interval holding `values`.
    #[must_use]
    pub fn of(values: impl IntoIterator<Item = f64>) -> Interval {
        values.into_iter().fold(Interval::EMPTY, |i, v| Interval {
            lo: i.lo.min(v),
            hi: i.hi.max(v),
        })
    }

    /// True when the two share a point.
    #[must_use]
    #[inline]
    pub fn overlaps(&self, o: &Interval) -> bool {
        self.lo <= o.hi && o.lo <= self.hi
    }
}

/// An axis-aligned rectangle in the plane (pixel coordinates, for example).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower corner.
    pub lo: DVec2,
    /// Upper corner.
    pub hi: DVec2,
}

impl Rect {
    /// The smallest rectangle holding `points`.
    #[must_use]
    pub fn of(points: impl IntoIterator<Item = DVec2>) -> Rect {
        points.into_iter().fold(
            Rect {
                lo: DVec2::INFINITY,
                hi: DVec2::NEG_INFINITY,
            },
            |r, p| Rect {
                lo: r.lo.min(p),
                hi: r.hi.max(p),
            },
        )
    }

    /// True when the two share a point.
    #[must_use]
    #[inline]
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.lo.x <= o.hi.x && o.lo.x <= self.hi.x && self.lo.y <= o.hi.y && o.lo.y <= self.hi.y
    }
}

/// An axis-aligned box in space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub lo: DVec3,
    /// Upper corner.
    pub hi: DVec3,
}

impl Aabb {
    /// The smallest box holding `points`.
    #[must_use]
    pub fn of(points: impl IntoIterator<Item = DVec3>) -> Aabb {
        points.into_iter().fold(
            Aabb {
                lo: DVec3::INFINITY,
                hi: DVec3::NEG_INFINITY,
            },
            |b, p| Aabb {
                lo: b.lo.min(p),
                hi: b.hi.max(p),
            },
        )
    }

    /// True when the two share a point.
    #[must_use]
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.lo.cmple(o.hi).all() && o.lo.cmple(self.hi).all()
    }
}

/// Widens `[lo, hi]`, computed as sums of two coordinates, by their rounding.
fn widened(lo: f64, hi: f64, mag: f64) -> (f64, f64) {
    let e = gamma(2) * mag;
    (lo - e, hi + e)
}

/// The 8-DOP of points in the plane: slabs along x, y, x + y and x - y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dop8 {
    /// `[lo, hi]` along x, y, x + y, x - y.
    pub slabs: [(f64, f64); 4],
}

impl Dop8 {
    /// The 8-DOP of `points`.
    #[must_use]
    pub fn of(points: impl IntoIterator<Item = DVec2>) -> Dop8 {
        let mut s = [(f64::INFINITY, f64::NEG_INFINITY); 4];
        let mut mag = 0.0f64;
        for p in points {
            let v = [p.x, p.y, p.x + p.y, p.x - p.y];
            for k in 0..4 {
                s[k] = (s[k].0.min(v[k]), s[k].1.max(v[k]));
            }
            mag = mag.max(p.x.abs() + p.y.abs());
        }
        for slab in &mut s[2..] {
            *slab = widened(slab.0, slab.1, mag);
        }
        Dop8 { slabs: s }
    }

    /// True when every slab overlaps.
    #[must_use]
    pub fn overlaps(&self, o: &Dop8) -> bool {
        self.slabs
            .iter()
            .zip(&o.slabs)
            .all(|(a, b)| a.0 <= b.1 && b.0 <= a.1)
    }
}

/// The 14-DOP of points in space: slabs along the three axes and the four diagonals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dop14 {
    /// `[lo, hi]` along x, y, z, x+y+z, x+y-z, x-y+z, -x+y+z.
    pub slabs: [(f64, f64); 7],
}

impl Dop14 {
    /// The 14-DOP of `points`.
    #[must_use]
    pub fn of(points: impl IntoIterator<Item = DVec3>) -> Dop14 {
        let mut s = [(f64::INFINITY, f64::NEG_INFINITY); 7];
        let mut mag = 0.0f64;
        for p in points {
            let v = [
                p.x,
                p.y,
                p.z,
                p.x + p.y + p.z,
                p.x + p.y - p.z,
                p.x - p.y + p.z,
                -p.x + p.y + p.z,
            ];
            for k in 0..7 {
                s[k] = (s[k].0.min(v[k]), s[k].1.max(v[k]));
            }
            mag = mag.max(p.x.abs() + p.y.abs() + p.z.abs());
        }
        for slab in &mut s[3..] {
            *slab = widened(slab.0, slab.1, mag * (1.0 + gamma(1)));
        }
        Dop14 { slabs: s }
    }

    /// True when every slab overlaps.
    #[must_use]
    pub fn overlaps(&self, o: &Dop14) -> bool {
        self.slabs
            .iter()
            .zip(&o.slabs)
            .all(|(a, b)| a.0 <= b.1 && b.0 <= a.1)
    }
}

/// A bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub centre: DVec3,
    /// Radius (widened by its rounding, so every point is inside).
    pub radius: f64,
}

impl Sphere {
    /// A sphere holding `points` (Ritter 1990: a first guess from a far pair, grown for any
    /// point outside; within about 5-20% of the smallest), or None for no points.
    #[must_use]
    pub fn of(points: &[DVec3]) -> Option<Sphere> {
        let first = *points.first()?;
        let far = |from: DVec3| {
            points
                .iter()
                .copied()
                .max_by(|a, b| {
                    (*a - from)
                        .length_squared()
                        .total_cmp(&(*b - from).length_squared())
                })
                .unwrap_or(from)
        };
        let a = far(first);
        let b = far(a);
        let mut centre = (a + b) * 0.5;
        let mut radius = (b - a).length() * 0.5;
        for &p in points {
            let d = (p - centre).length();
            if d > radius {
                let r = (radius + d) * 0.5;
                centre += (p - centre) * ((r - radius) / d);
                radius = r;
            }
        }
        // Every point within the radius despite the rounding of the updates.
        let worst = points
            .iter()
            .map(|&p| (p - centre).length())
            .fold(radius, f64::max);
        let mag = centre.abs().max_element() + worst;
        Some(Sphere {
            centre,
            radius: worst * (1.0 + gamma(8)) + gamma(8) * mag,
        })
    }

    /// True when the two balls share a point.
    #[must_use]
    pub fn overlaps(&self, o: &Sphere) -> bool {
        let d = (self.centre - o.centre).length();
        d * (1.0 - gamma(4)) <= self.radius + o.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disjoint_volumes_say_so_and_touching_ones_overlap() {
        let a = [DVec3::ZERO, DVec3::ONE];
        let b = [DVec3::splat(2.0), DVec3::splat(3.0)];
        let c = [DVec3::ONE, DVec3::splat(2.0)];
        assert!(!Aabb::of(a).overlaps(&Aabb::of(b)));
        assert!(Aabb::of(a).overlaps(&Aabb::of(c)));
        assert!(!Dop14::of(a).overlaps(&Dop14::of(b)));
        assert!(!Sphere::of(&a).unwrap().overlaps(&Sphere::of(&b).unwrap()));
        assert!(Interval::of([0.0, 1.0]).overlaps(&Interval::of([1.0, 2.0])));
        assert!(!Interval::of([0.0, 1.0]).overlaps(&Interval::of([1.5, 2.0])));
    }

    #[test]
    fn dops_cut_corners_that_boxes_keep() {
        // Two triangles whose boxes overlap but whose diagonal slabs do not.
        let a = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        let b = [
            DVec2::new(1.0, 1.0),
            DVec2::new(0.9, 1.0),
            DVec2::new(1.0, 0.9),
        ];
        assert!(Rect::of(a).overlaps(&Rect::of(b)));
        assert!(!Dop8::of(a).overlaps(&Dop8::of(b)));
    }

    #[test]
    fn a_sphere_holds_its_points() {
        let pts: Vec<DVec3> = (0..50)
            .map(|i| {
                let t = f64::from(i) * 0.37;
                DVec3::new(t.cos() * 3.0, t.sin() * 2.0, (t * 1.7).sin())
            })
            .collect();
        let s = Sphere::of(&pts).unwrap();
        assert!(pts.iter().all(|&p| (p - s.centre).length() <= s.radius));
        assert!(s.radius < 3.0 * 1.2, "{s:?}");
    }
}
