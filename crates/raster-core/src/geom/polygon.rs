//! Polygons with their face ids: splitting by a plane, and exact convexity.
//!
//! Splitting ([`Polygon::split`], after Sutherland and Hodgman
//! 1974) classifies every vertex exactly ([`Plane::side`]), puts vertices on the plane into
//! both pieces and computes each crossing point once from the edge's endpoints taken in a
//! canonical order, so two polygons sharing an edge get bit-identical split points there.
//! Pieces keep the face id and are flagged as split. O(n) per polygon of n vertices.
//! Degenerate input: a polygon whose Newell normal is zero has no plane (`None`); a piece
//! with fewer than three vertices is dropped.

use glam::{DVec2, DVec3};

use crate::geom::plane::Plane;
use crate::geom::predicates::{Side, orient2d};
use crate::geom::triangulate::newell_normal;

/// A polygon in view space with the id of the face it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// Face id (CONVENTIONS.md): kept through every split and clip.
    pub face: u32,
    /// True when this polygon is a piece of a split (not a whole face or triangle).
    pub split: bool,
    /// Vertices, wound as in the scene.
    pub points: Vec<DVec3>,
}

/// The result of [`Polygon::split`].
#[derive(Debug, Clone, PartialEq)]
pub enum Split {
    /// Every vertex is in front of the plane or on it (some strictly in front).
    Front(Polygon),
    /// Every vertex is behind the plane or on it (some strictly behind).
    Back(Polygon),
    /// Every vertex lies exactly on the plane.
    Coplanar(Polygon),
    /// The plane cuts the polygon: the piece in front and the piece behind (either may be
    /// `None` when it would have fewer than three vertices).
    Spanning {
        /// The part in front.
        front: Option<Polygon>,
        /// The part behind.
        back: Option<Polygon>,
    },
}

impl Polygon {
    /// The largest coordinate magnitude of its vertices: the scale of the rounding of points
    /// computed from them (crossing points are off by a few ulps of it).
    #[must_use]
    pub fn scale(&self) -> f64 {
        self.points
            .iter()
            .map(|p| p.abs().max_element())
            .fold(0.0, f64::max)
    }

    /// Its plane (see [`Plane::from_points`]).
    #[must_use]
    pub fn plane(&self) -> Option<Plane> {
        Plane::from_points(&self.points)
    }

    /// Area (the length of the Newell vector area; exact for planar polygons up to rounding).
    #[must_use]
    pub fn area(&self) -> f64 {
        newell_normal(&self.points).length() / 2.0
    }

    /// Splits the polygon by `plane`, classifying every vertex exactly ([`Plane::side`]).
    #[must_use]
    pub fn split(&self, plane: &Plane) -> Split {
        let sides: Vec<Side> = self.points.iter().map(|&p| plane.side(p)).collect();
        let front = sides.contains(&Side::Front);
        let back = sides.contains(&Side::Back);
        match (front, back) {
            (false, false) => return Split::Coplanar(self.clone()),
            (true, false) => return Split::Front(self.clone()),
            (false, true) => return Split::Back(self.clone()),
            (true, true) => {}
        }
        let n = self.points.len();
        let mut f = Vec::with_capacity(n + 1);
        let mut b = Vec::with_capacity(n + 1);
        for i in 0..n {
            let j = (i + 1) % n;
            let (p, q) = (self.points[i], self.points[j]);
            let (sp, sq) = (sides[i], sides[j]);
            match sp {
                Side::Front => f.push(p),
                Side::Back => b.push(p),
                Side::On => {
                    f.push(p);
                    b.push(p);
                }
            }
            if (sp == Side::Front && sq == Side::Back) || (sp == Side::Back && sq == Side::Front) {
                let x = crossing(plane, p, q);
                f.push(x);
                b.push(x);
            }
        }
        let piece = |points: Vec<DVec3>| {
            (points.len() >= 3).then_some(Polygon {
                face: self.face,
                split: true,
                points,
            })
        };
        Split::Spanning {
            front: piece(f),
            back: piece(b),
        }
    }
}

/// The point where segment `p q` (strictly on opposite sides) crosses `plane`, computed from
/// the endpoints in a canonical order so that the result does not depend on the direction
/// the edge is walked.
fn crossing(plane: &Plane, p: DVec3, q: DVec3) -> DVec3 {
    let (a, b) = if p.to_array() <= q.to_array() {
        (p, q)
    } else {
        (q, p)
    };
    let (da, db) = (plane.distance(a), plane.distance(b));
    let t = if da == db {
        0.5
    } else {
        (da / (da - db)).clamp(0.0, 1.0)
    };
    a + (b - a) * t
}

/// True when polygon `p`, projected along `normal` on the plane of its dominant axis, is
/// convex: every other vertex lies on the inner side of every edge, or on it (exact
/// orientation tests, O(n^2)). A polygon that turns one way but winds more than once (a
/// pentagram) is not convex.
#[must_use]
pub fn is_convex(p: &[DVec3], normal: DVec3) -> bool {
    let a = normal.abs();
    let (u, v, flip) = if a.x >= a.y && a.x >= a.z {
        (1, 2, normal.x < 0.0)
    } else if a.y >= a.z {
        (2, 0, normal.y < 0.0)
    } else {
        (0, 1, normal.z < 0.0)
    };
    let q = |i: usize| {
        let w = p[i % p.len()];
        DVec2::new(w[u], w[v])
    };
    let n = p.len();
    (0..n).all(|i| {
        (0..n).all(|j| {
            let turn = orient2d(q(i), q(i + 1), q(j));
            if flip { turn <= 0.0 } else { turn >= 0.0 }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn poly(points: &[[f64; 3]]) -> Polygon {
        Polygon {
            face: 7,
            split: false,
            points: points.iter().map(|&p| DVec3::from(p)).collect(),
        }
    }

    #[test]
    fn plane_of_a_square_and_its_sides() {
        let p = poly(&[
            [0.0, 0.0, -2.0],
            [1.0, 0.0, -2.0],
            [1.0, 1.0, -2.0],
            [0.0, 1.0, -2.0],
        ]);
        let pl = p.plane().unwrap();
        assert_eq!(pl.normal, DVec3::Z);
        assert_eq!(pl.offset, 2.0);
        assert!(
            pl.thickness > 0.0 && pl.thickness < 1e-14,
            "{}",
            pl.thickness
        );
        assert_eq!(pl.side(DVec3::new(0.3, 0.3, -1.0)), Side::Front);
        assert_eq!(pl.side(DVec3::new(0.3, 0.3, -3.0)), Side::Back);
        assert_eq!(pl.side(DVec3::new(5.0, -9.0, -2.0)), Side::On);
        // One ulp off the plane is decided exactly.
        assert_eq!(
            pl.side(DVec3::new(0.5, 0.5, (-2.0f64).next_up())),
            Side::Front
        );
        assert_eq!(pl.flipped().side(DVec3::new(0.3, 0.3, -1.0)), Side::Back);
        // Degenerate polygons have no plane.
        assert!(
            poly(&[[0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]])
                .plane()
                .is_none()
        );
    }

    #[test]
    fn split_keeps_face_and_shares_crossing_points() {
        let sq = poly(&[
            [0.0, 0.0, -2.0],
            [2.0, 0.0, -2.0],
            [2.0, 2.0, -2.0],
            [0.0, 2.0, -2.0],
        ]);
        let cut = Plane::from_points(&[
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(0.5, 0.0, -1.0),
        ])
        .unwrap();
        let Split::Spanning {
            front: Some(f),
            back: Some(b),
        } = sq.split(&cut)
        else {
            panic!("spans")
        };
        assert!(f.split && b.split && f.face == 7 && b.face == 7);
        assert!((f.area() + b.area() - 4.0).abs() < 1e-12);
        // The same cut of the neighbour sharing edge x = 0..2, y = 2 walked the other way
        // gives the same crossing point, bit for bit.
        let up = poly(&[
            [0.0, 2.0, -2.0],
            [2.0, 2.0, -2.0],
            [2.0, 4.0, -2.0],
            [0.0, 4.0, -2.0],
        ]);
        let Split::Spanning {
            front: Some(f2),
            back: Some(b2),
        } = up.split(&cut)
        else {
            panic!("spans")
        };
        let shared =
            |a: &Polygon, b: &Polygon| a.points.iter().filter(|p| b.points.contains(p)).count();
        assert!(shared(&f, &f2) + shared(&b, &b2) >= 2);
        // A plane through a vertex and the opposite vertex: both pieces contain them.
        let diag = Plane::from_points(&[
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 2.0, 0.0),
            DVec3::new(0.0, 0.0, -1.0),
        ])
        .unwrap();
        match sq.split(&diag) {
            Split::Spanning {
                front: Some(f),
                back: Some(b),
            } => {
                assert_eq!((f.points.len(), b.points.len()), (3, 3));
                assert!((f.area() - 2.0).abs() < 1e-12 && (b.area() - 2.0).abs() < 1e-12);
            }
            s => panic!("{s:?}"),
        }
        assert!(matches!(
            sq.split(&Plane::from_points(&sq.points).unwrap()),
            Split::Coplanar(_)
        ));
    }

    #[test]
    fn convexity_is_exact_and_rejects_stars() {
        let square: Vec<DVec3> = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
            .iter()
            .map(|p| DVec3::new(p[0], p[1], -1.0))
            .collect();
        assert!(is_convex(&square, DVec3::Z));
        assert!(is_convex(
            &square.iter().rev().copied().collect::<Vec<_>>(),
            -DVec3::Z
        ));
        // A pentagram turns one way at every vertex but winds twice.
        let star: Vec<DVec3> = (0..5)
            .map(|k| {
                let a = f64::from(k * 2) * std::f64::consts::TAU / 5.0;
                DVec3::new(a.cos(), a.sin(), -1.0)
            })
            .collect();
        assert!(!is_convex(&star, DVec3::Z));
        // A dent of one ulp is not convex.
        let mut dent = square.clone();
        dent.insert(1, DVec3::new(0.5, 1e-300, -1.0));
        assert!(!is_convex(&dent, DVec3::Z));
        dent[1].y = 0.0;
        assert!(is_convex(&dent, DVec3::Z));
    }

    proptest! {
        /// Split pieces' areas sum to the original's; every piece lies on its side.
        #[test]
        fn split_areas_sum_to_the_original(
            pts in prop::collection::vec((-1e3f64..1e3, -1e3f64..1e3), 3..9),
            z in -1e3f64..-1.0,
            a in 0.0f64..std::f64::consts::TAU,
            c in -1e3f64..1e3,
            scale in prop::sample::select(vec![1e-6, 1.0, 1e6]),
        ) {
            // A convex polygon: the points' convex hull, in the plane z.
            let mut v: Vec<DVec2> = pts.iter().map(|&(x, y)| DVec2::new(x, y) * scale).collect();
            v.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
            v.dedup();
            let hull = convex_hull(&v);
            prop_assume!(hull.len() >= 3);
            let p = Polygon {
                face: 3,
                split: false,
                points: hull.iter().map(|q| DVec3::new(q.x, q.y, z * scale)).collect(),
            };
            prop_assume!(p.plane().is_some());
            let n = DVec3::new(a.cos(), a.sin(), 0.3);
            let o = n * c * scale / n.length_squared();
            let cut = Plane::from_points(&[o, o + n.any_orthonormal_vector(), o + n.cross(n.any_orthonormal_vector())]).unwrap();
            let total = p.area();
            match p.split(&cut) {
                Split::Spanning { front, back } => {
                    let sum = front.as_ref().map_or(0.0, Polygon::area) + back.as_ref().map_or(0.0, Polygon::area);
                    prop_assert!((sum - total).abs() <= 1e-9 * total, "{sum} vs {total}");
                    for q in front.iter().flat_map(|f| &f.points) {
                        prop_assert!(cut.distance(*q) >= -cut.distance_error(*q) * 4.0);
                    }
                    for q in back.iter().flat_map(|f| &f.points) {
                        prop_assert!(cut.distance(*q) <= cut.distance_error(*q) * 4.0);
                    }
                }
                Split::Front(f) | Split::Back(f) | Split::Coplanar(f) => prop_assert_eq!(f, p),
            }
        }
    }

    fn convex_hull(p: &[DVec2]) -> Vec<DVec2> {
        // Andrew's monotone chain over sorted points, counter-clockwise.
        let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
        let mut lower: Vec<DVec2> = Vec::new();
        for &q in p {
            while lower.len() >= 2
                && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0
            {
                lower.pop();
            }
            lower.push(q);
        }
        let mut upper: Vec<DVec2> = Vec::new();
        for &q in p.iter().rev() {
            while upper.len() >= 2
                && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0
            {
                upper.pop();
            }
            upper.push(q);
        }
        lower.pop();
        upper.pop();
        lower.extend(upper);
        lower
    }
}
