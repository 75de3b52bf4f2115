//! Polygons in view space with their face ids: planes with error bounds, exact side-of-plane
//! classification, splitting by a plane, and the clipped screen polygon of each.
//!
//! A [`Plane`] is the plane through a polygon's anchor: the fan triangle of largest area
//! facing along its Newell normal (Sutherland, Sproull and Schumacker 1974), normalised, in
//! f64, with a bound on its coefficients' error. [`Plane::side`] is exact against the
//! anchor's plane: a floating-point filter decides the easy cases with a proven bound
//! ([`Plane::distance_error`], pbrt's `gamma(n)` analysis), the sign of Shewchuk's
//! `orient3d` ([`crate::predicates`]) the rest. Its [`Plane::thickness`] says how far the
//! polygon's own vertices lie from it: zero for triangles, rounding for planar faces, the
//! non-planarity for the rest. Splitting ([`Polygon::split`], after Sutherland and Hodgman
//! 1974) classifies every vertex exactly, puts vertices on the plane into both pieces and
//! computes each crossing point once from the edge's endpoints taken in a canonical order,
//! so two polygons sharing an edge get bit-identical split points there. Pieces keep the
//! face id and are flagged as split. O(n) per polygon of n vertices. Degenerate input: a
//! polygon whose Newell normal is zero has no plane (`None`); a piece with fewer than three
//! vertices is dropped.

use glam::{DVec2, DVec3, DVec4};

use crate::clip::ClipVolume;
use crate::predicates::{Side, orient3d};
use crate::raster::ScreenPlane;
use crate::triangulate::newell_normal;
use crate::view::View;

/// `gamma(n) = n u / (1 - n u)` with `u` the f64 unit roundoff: the bound on the relative
/// error of `n` successive roundings (Higham 2002; pbrt's `gamma`).
#[must_use]
#[inline]
pub fn gamma(n: u32) -> f64 {
    let nu = f64::from(n) * f64::EPSILON * 0.5;
    nu / (1.0 - nu)
}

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
    /// Clipped vertices in clip space `(x / hx, y / hy, depth, w)` ([`View::to_clip`]).
    pub clip: Vec<DVec4>,
    /// The same vertices in pixel coordinates (y down).
    pub screen: Vec<DVec2>,
    /// Nearness over the image: larger is nearer ([`View::nearness_range`]).
    pub nearness: ScreenPlane,
}

/// Reusable buffers for [`View::clip_polygon`].
#[derive(Debug, Default, Clone)]
pub struct ClipScratch {
    poly: Vec<DVec4>,
    tmp: Vec<DVec4>,
}

impl crate::scene::Scene {
    /// The world-space polygon of face `face`, as in the scene.
    #[must_use]
    pub fn face_polygon(&self, face: u32) -> Polygon {
        let p = self.positions();
        Polygon {
            face,
            split: false,
            points: self
                .face_vertices(face)
                .iter()
                .map(|&i| p[i as usize].as_dvec3())
                .collect(),
        }
    }

    /// The scene's polygons in world space, for methods that order them once for many views
    /// (BSP trees, octrees, clusters): each face whole where it is convex and exactly planar
    /// (every vertex on its anchor's plane, by the exact predicate: then its depths are its
    /// triangles' in every view), its triangles of the shared triangulation otherwise; in face
    /// order. Zero-area faces and triangles are left out.
    #[must_use]
    pub fn polygons(&self) -> Vec<Polygon> {
        let tf = self.triangle_faces();
        let pos = self.positions();
        let mut out = Vec::with_capacity(self.face_count());
        let mut t = 0usize;
        for face in 0..self.face_count() as u32 {
            let start = t;
            while t < tf.len() && tf[t] == face {
                t += 1;
            }
            let poly = self.face_polygon(face);
            if let Some(plane) = poly.plane()
                && poly.points.iter().all(|&p| plane.side(p) == Side::On)
                && is_convex(&poly.points, plane.normal)
            {
                out.push(poly);
                continue;
            }
            for tri in start..t {
                let p = Polygon {
                    face,
                    split: false,
                    points: self.triangles()[tri]
                        .iter()
                        .map(|&i| pos[i as usize].as_dvec3())
                        .collect(),
                };
                if p.plane().is_some() {
                    out.push(p);
                }
            }
        }
        out
    }
}

impl View<'_> {
    /// The view-space polygon of face `face`, as in the scene.
    #[must_use]
    pub fn face_polygon(&self, face: u32) -> Polygon {
        let vp = self.view_positions();
        Polygon {
            face,
            split: false,
            points: self
                .scene()
                .face_vertices(face)
                .iter()
                .map(|&i| vp[i as usize])
                .collect(),
        }
    }

    /// The view-space polygon of scene triangle `t` (with its face's id).
    #[must_use]
    pub fn triangle_polygon(&self, t: u32) -> Polygon {
        Polygon {
            face: self.scene().triangle_faces()[t as usize],
            split: false,
            points: self.triangle(t).to_vec(),
        }
    }

    /// The polygons of the scene that a polygon method can work on exactly, in face order:
    /// each face as one polygon where it is convex and planar to within `1e-7` of the depth
    /// of its nearest vertex (perspective; `1e-9` of its size in an orthographic view; every
    /// triangle is), its triangles of the shared triangulation otherwise, so that the polygons
    /// cover what the triangles cover and carry the same depths to within a hundredth of the
    /// depth tie band (1e-5 relative). Zero-area faces and triangles are left out.
    #[must_use]
    pub fn polygons(&self) -> Vec<Polygon> {
        let scene = self.scene();
        let tf = scene.triangle_faces();
        let mut out = Vec::with_capacity(scene.face_count());
        let mut t = 0usize;
        for face in 0..scene.face_count() as u32 {
            let start = t;
            while t < tf.len() && tf[t] == face {
                t += 1;
            }
            let poly = self.face_polygon(face);
            if let Some(plane) = poly.plane() {
                // Whole when its plane is within 1e-7 of the nearest vertex's depth of every
                // vertex: depths then differ from its triangles' by less than 1e-7 relative,
                // a hundredth of the depth tie band (and no face crossing the eye's plane).
                let min_depth = poly
                    .points
                    .iter()
                    .map(|p| {
                        if self.camera().is_perspective() {
                            -p.z
                        } else {
                            f64::INFINITY
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                let flat = if self.camera().is_perspective() {
                    min_depth > 0.0 && plane.thickness <= 1e-7 * min_depth
                } else {
                    let size = poly
                        .points
                        .iter()
                        .map(|&p| (p - poly.points[0]).length())
                        .fold(0.0, f64::max);
                    plane.thickness <= 1e-9 * size
                };
                if flat && is_convex(&poly.points, plane.normal) {
                    out.push(poly);
                    continue;
                }
            }
            for tri in start..t {
                let p = self.triangle_polygon(tri as u32);
                if p.plane().is_some() {
                    out.push(p);
                }
            }
        }
        out
    }

    /// Per face, which way it faces the eye, exactly: `Front` when the eye is on the side
    /// its normal points to (the face is counter-clockwise as seen), `Back` when not, `On`
    /// when the eye lies in its plane (edge-on) or the face is degenerate. Decided on the
    /// face's anchor ([`Plane::anchor`]) with exact predicates: the eye (the origin of view
    /// space) against its plane in a perspective view, the sign of its projected area in an
    /// orthographic one.
    #[must_use]
    pub fn facing(&self) -> Vec<Side> {
        use rayon::prelude::*;
        (0..self.scene().face_count() as u32)
            .into_par_iter()
            .map(|f| self.face_facing(f))
            .collect()
    }

    /// Which way face `f` faces the eye ([`View::facing`] for one face).
    #[must_use]
    pub fn face_facing(&self, f: u32) -> Side {
        let vp = self.view_positions();
        let verts = self.scene().face_vertices(f);
        let anchor = if verts.len() == 3 {
            let t = [0, 1, 2].map(|k| vp[verts[k] as usize]);
            // A triangle is its own anchor; a degenerate one faces nowhere.
            if (t[1] - t[0]).cross(t[2] - t[0]) == DVec3::ZERO {
                return Side::On;
            }
            t
        } else {
            let Some(pl) = self.face_polygon(f).plane() else {
                return Side::On;
            };
            pl.anchor
        };
        self.anchor_facing(anchor)
    }

    /// Which way the plane through view-space triangle `anchor` (wound as it is) faces the
    /// eye, exactly: the eye against the plane (perspective), the sign of the projected area
    /// (orthographic); `On` when edge-on.
    #[must_use]
    pub fn anchor_facing(&self, anchor: [DVec3; 3]) -> Side {
        let [a, b, c] = anchor;
        if self.camera().is_perspective() {
            crate::predicates::side_of_plane(a, b, c, DVec3::ZERO)
        } else {
            Side::of(crate::predicates::orient2d(
                a.truncate(),
                b.truncate(),
                c.truncate(),
            ))
        }
    }

    /// The view-space polygon of world-space polygon `poly` (same face id and split flag;
    /// vertices of the scene map to exactly [`View::view_positions`]).
    #[must_use]
    pub fn to_view_polygon(&self, poly: &Polygon) -> Polygon {
        Polygon {
            face: poly.face,
            split: poly.split,
            points: poly
                .points
                .iter()
                .map(|&p| self.camera().to_view(p))
                .collect(),
        }
    }

    /// The clipped screen polygons of [`View::polygons`], in their order (parallel,
    /// deterministic): what polygon methods rasterize.
    #[must_use]
    pub fn screen_polygons(&self) -> Vec<ScreenPolygon> {
        use rayon::prelude::*;
        self.polygons()
            .par_iter()
            .map_init(ClipScratch::default, |scratch, p| {
                self.screen_polygon(p, scratch)
            })
            .flatten()
            .collect()
    }

    /// Clips view-space polygon `points` to the view volume (near and far planes, and the
    /// four sides when `sides`), in homogeneous clip space (Sutherland and Hodgman 1974):
    /// the one clip loop that triangles, faces and split pieces all go through. Returns the
    /// clipped clip-space vertices, or None when nothing is left.
    pub fn clip_polygon<'a>(
        &self,
        points: impl IntoIterator<Item = DVec3>,
        sides: bool,
        scratch: &'a mut ClipScratch,
    ) -> Option<&'a [DVec4]> {
        let vol = ClipVolume {
            near: self.camera().near(),
            far: self.camera().far(),
            sides,
        };
        scratch.poly.clear();
        scratch
            .poly
            .extend(points.into_iter().map(|p| self.to_clip(p)));
        vol.clip_polygon(&mut scratch.poly, &mut scratch.tmp)
            .then_some(&scratch.poly[..])
    }

    /// The clipped screen polygon of `poly` (None when it is outside the view volume, or
    /// edge-on to the eye). The nearness plane is that of `poly`'s own plane.
    #[must_use]
    pub fn screen_polygon(
        &self,
        poly: &Polygon,
        scratch: &mut ClipScratch,
    ) -> Option<ScreenPolygon> {
        let plane = poly.plane()?;
        let nearness = self.nearness_plane(plane.anchor)?;
        let clip = self.clip_polygon(poly.points.iter().copied(), true, scratch)?;
        let clipped = clip.len() != poly.points.len()
            || clip
                .iter()
                .zip(&poly.points)
                .any(|(c, &p)| *c != self.to_clip(p));
        Some(ScreenPolygon {
            face: poly.face,
            split: poly.split || clipped,
            clip: clip.to_vec(),
            screen: clip.iter().map(|&c| self.clip_to_screen(c)).collect(),
            nearness,
        })
    }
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
            let turn = crate::predicates::orient2d(q(i), q(i + 1), q(j));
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
