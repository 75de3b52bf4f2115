//! Triangles in f64 with their face ids ([`TriangleSet`]), the closest-hit record ([`Hit`])
//! and the brute-force closest hit every BVH query is checked against.
//!
//! Ties: among hits at exactly the same `t` the smallest face id wins, then the smallest
//! triangle index ([`Hit`]'s order), so every query path returns the same hit. O(n) per
//! brute-force query.

use glam::DVec3;

use crate::ray::watertight::{TriangleHit, WatertightRay};

/// A closest hit: which triangle and face, where along the ray, and its barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Scene triangle index.
    pub triangle: u32,
    /// Face id.
    pub face: u32,
    /// Ray parameter (the view depth for rays from [`crate::View::pixel_ray`]).
    pub t: f64,
    /// Barycentric weight of the triangle's vertex 1.
    pub u: f64,
    /// Barycentric weight of the triangle's vertex 2.
    pub v: f64,
}

impl Hit {
    /// The hit as a triangle hit (for [`TriangleHit::surface`]).
    #[must_use]
    pub fn triangle_hit(&self) -> TriangleHit {
        TriangleHit {
            t: self.t,
            u: self.u,
            v: self.v,
        }
    }

    #[inline]
    pub(super) fn better_than(&self, other: &Option<Hit>) -> bool {
        match other {
            None => true,
            Some(o) => (self.t, self.face, self.triangle) < (o.t, o.face, o.triangle),
        }
    }
}

/// Triangles in f64 with their face ids, in one space (view space for a [`crate::View`],
/// world space for a scene): what a [`Bvh`](crate::ray::Bvh) is built over. Triangle `i` is the `i`-th
/// pushed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleSet {
    /// Vertices of each triangle.
    pub vertices: Vec<[DVec3; 3]>,
    /// Face id of each triangle.
    pub faces: Vec<u32>,
}

impl TriangleSet {
    /// Number of triangles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// True when there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The closest hit by testing every triangle: the reference for [`Bvh`](crate::ray::Bvh) (the same hit,
    /// by the same tie rule).
    #[must_use]
    pub fn closest_hit_brute(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
    ) -> Option<Hit> {
        brute(
            self.vertices
                .iter()
                .zip(&self.faces)
                .enumerate()
                .map(|(i, (v, &f))| (*v, f, i as u32)),
            origin,
            dir,
            tmin,
            tmax,
        )
    }
}

/// The closest of `tris` (vertices, face id, triangle index) by the tie rule of the module.
pub(crate) fn brute(
    tris: impl Iterator<Item = ([DVec3; 3], u32, u32)>,
    origin: DVec3,
    dir: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<Hit> {
    let wr = WatertightRay::new(origin, dir);
    let mut best: Option<Hit> = None;
    let mut limit = tmax;
    for (v, face, triangle) in tris {
        if let Some(h) = wr.intersect(v[0], v[1], v[2], tmin, limit) {
            let cand = Hit {
                triangle,
                face,
                t: h.t,
                u: h.u,
                v: h.v,
            };
            if cand.better_than(&best) {
                best = Some(cand);
                limit = h.t;
            }
        }
    }
    best
}
