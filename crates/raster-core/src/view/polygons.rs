//! A view's polygons: faces and triangles in view space, their facing (exact), and their
//! clipped screen polygons (Sutherland and Hodgman 1974, in homogeneous clip space).
//!
//! O(n) per polygon of n vertices. Degenerate input: zero-area faces and triangles are left
//! out of [`View::polygons`]; a polygon with no plane or edge-on to the eye has no screen
//! polygon.

use glam::{DVec3, DVec4};

use crate::geom::clip::{ClipScratch, ClipVolume};
use crate::geom::polygon::{Polygon, is_convex};
use crate::geom::predicates::{Side, orient2d, side_of_plane};
use crate::raster::polygon::ScreenPolygon;
use crate::view::space::View;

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
    /// face's anchor ([`Plane::anchor`](crate::geom::Plane::anchor)) with exact predicates: the eye (the origin of view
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
            side_of_plane(a, b, c, DVec3::ZERO)
        } else {
            Side::of(orient2d(a.truncate(), b.truncate(), c.truncate()))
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
