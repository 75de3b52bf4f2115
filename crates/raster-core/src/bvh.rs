//! Ray queries over a view's triangles: an obvhs CWBVH (Ylitie, Karras and Laine 2017, built
//! by PLOC, Meister and Bittner 2018) traversed with our own watertight triangle test.
//!
//! obvhs's bundled triangle test and its slab test on zero-thickness boxes lose rays through
//! shared edges (../shared/DEPENDENCIES.md section 4.4), so the BVH is built from AABBs padded
//! by 16 ulps of their largest coordinate, the traversal ray is f32 but every triangle test is
//! the f64 watertight test of [`crate::ray`] on the f64 view-space triangle. Build
//! O(n log n), query O(log n) expected. Ties: among hits at exactly the same `t` the smallest
//! face id wins (then the smallest triangle index), so the BVH and the brute-force loop
//! ([`brute_closest_hit`]) return the same hit, bit for bit, whatever the traversal order.

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::{Boundable, BvhBuildParams};

use crate::ray::WatertightRay;
use crate::view::View;

/// A closest hit: which triangle and face, where along the ray, and its barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Scene triangle index.
    pub triangle: u32,
    /// Face id.
    pub face: u32,
    /// Ray parameter (the view depth for rays from [`View::pixel_ray`]).
    pub t: f64,
    /// Barycentric weight of the triangle's vertex 1.
    pub u: f64,
    /// Barycentric weight of the triangle's vertex 2.
    pub v: f64,
}

impl Hit {
    #[inline]
    fn better_than(&self, other: &Option<Hit>) -> bool {
        match other {
            None => true,
            Some(o) => (self.t, self.face, self.triangle) < (o.t, o.face, o.triangle),
        }
    }
}

/// Build quality presets (obvhs's, from fastest build to best traversal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuildPreset {
    /// `BvhBuildParams::fastest_build`.
    Fastest,
    /// `very_fast_build`.
    VeryFast,
    /// `fast_build`.
    Fast,
    /// `medium_build` (the default).
    Medium,
    /// `slow_build` (pre-splitting is ignored for padded boxes).
    Slow,
}

impl BuildPreset {
    /// Every preset, fastest build first.
    pub const ALL: [BuildPreset; 5] = [
        BuildPreset::Fastest,
        BuildPreset::VeryFast,
        BuildPreset::Fast,
        BuildPreset::Medium,
        BuildPreset::Slow,
    ];
    /// Stable name for tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            BuildPreset::Fastest => "fastest",
            BuildPreset::VeryFast => "very-fast",
            BuildPreset::Fast => "fast",
            BuildPreset::Medium => "medium",
            BuildPreset::Slow => "slow",
        }
    }
    fn params(self) -> BvhBuildParams {
        match self {
            BuildPreset::Fastest => BvhBuildParams::fastest_build(),
            BuildPreset::VeryFast => BvhBuildParams::very_fast_build(),
            BuildPreset::Fast => BvhBuildParams::fast_build(),
            BuildPreset::Medium => BvhBuildParams::medium_build(),
            BuildPreset::Slow => BvhBuildParams::slow_build(),
        }
    }
}

#[derive(Clone, Copy)]
struct PaddedBox(Aabb);

impl Boundable for PaddedBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

fn padded_aabb(v: &[DVec3; 3]) -> Aabb {
    let lo = v[0].min(v[1]).min(v[2]);
    let hi = v[0].max(v[1]).max(v[2]);
    let m = lo.abs().max(hi.abs()).max_element().max(1e-30) as f32;
    let eps = Vec3A::splat(m * 16.0 * f32::EPSILON);
    // Rounding to f32 moves a coordinate by at most half an ulp of m: far inside eps.
    Aabb::new(
        Vec3A::from(lo.as_vec3()) - eps,
        Vec3A::from(hi.as_vec3()) + eps,
    )
}

/// A BVH over a view's triangles, in view space.
#[derive(Debug)]
pub struct Bvh {
    bvh: CwBvh,
    // Triangles in BVH slot order: vertices, face id, scene triangle index.
    tris: Vec<([DVec3; 3], u32, u32)>,
    // BVH slot of each scene triangle.
    slot_of: Vec<u32>,
    build_time: Duration,
}

impl Bvh {
    /// Builds the BVH of `view`'s triangles with a preset.
    #[must_use]
    pub fn build(view: &View<'_>, preset: BuildPreset) -> Self {
        let start = std::time::Instant::now();
        let n = view.scene().triangles().len();
        let verts: Vec<[DVec3; 3]> = (0..n as u32).map(|t| view.triangle(t)).collect();
        let boxes: Vec<PaddedBox> = verts.iter().map(|v| PaddedBox(padded_aabb(v))).collect();
        let bvh =
            obvhs::cwbvh::builder::build_cwbvh(&boxes, preset.params(), &mut Duration::default());
        let faces = view.scene().triangle_faces();
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| (verts[i as usize], faces[i as usize], i))
            .collect();
        let mut slot_of = vec![0u32; n];
        for (slot, &i) in bvh.primitive_indices.iter().enumerate() {
            slot_of[i as usize] = slot as u32;
        }
        Self {
            bvh,
            tris,
            slot_of,
            build_time: start.elapsed(),
        }
    }

    /// Wall time the build took.
    #[must_use]
    pub fn build_time(&self) -> Duration {
        self.build_time
    }

    /// Number of nodes of the 8-wide tree.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.bvh.nodes.len()
    }

    fn traversal_ray(origin: DVec3, dir: DVec3, tmax: f64) -> Ray {
        let tmax = (tmax as f32).next_up();
        Ray::new(
            origin.as_vec3().into(),
            dir.as_vec3().into(),
            0.0,
            if tmax.is_nan() { f32::INFINITY } else { tmax },
        )
    }

    /// The closest hit with `t` in `[tmin, tmax]` (ties: smallest face id).
    #[must_use]
    pub fn closest_hit(&self, origin: DVec3, dir: DVec3, tmin: f64, tmax: f64) -> Option<Hit> {
        self.closest_hit_with_hint(origin, dir, tmin, tmax, None)
    }

    /// [`Bvh::closest_hit`], first testing scene triangle `hint` (for example the hit of the
    /// neighbouring pixel): a hit there bounds the traversal, which then only visits boxes
    /// that can hold a hit as near or nearer. The result is the same with or without a hint.
    #[must_use]
    pub fn closest_hit_with_hint(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        hint: Option<u32>,
    ) -> Option<Hit> {
        let wr = WatertightRay::new(origin, dir);
        let mut best: Option<Hit> = None;
        let mut limit = tmax;
        if let Some(&slot) = hint.and_then(|t| self.slot_of.get(t as usize)) {
            let (v, face, tri) = &self.tris[slot as usize];
            if let Some(h) = wr.intersect(v[0], v[1], v[2], tmin, limit) {
                best = Some(Hit {
                    triangle: *tri,
                    face: *face,
                    t: h.t,
                    u: h.u,
                    v: h.v,
                });
                limit = h.t;
            }
        }
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(
            Self::traversal_ray(origin, dir, limit),
            &mut hit,
            |_, slot| {
                let (v, face, tri) = &self.tris[slot];
                match wr.intersect(v[0], v[1], v[2], tmin, limit) {
                    Some(h) => {
                        let cand = Hit {
                            triangle: *tri,
                            face: *face,
                            t: h.t,
                            u: h.u,
                            v: h.v,
                        };
                        if cand.better_than(&best) {
                            best = Some(cand);
                            limit = h.t;
                            (h.t as f32).next_up()
                        } else {
                            f32::INFINITY
                        }
                    }
                    None => f32::INFINITY,
                }
            },
        );
        best
    }

    /// True when anything is hit with `t` in `[tmin, tmax]` (shadow rays).
    #[must_use]
    pub fn any_hit(&self, origin: DVec3, dir: DVec3, tmin: f64, tmax: f64) -> bool {
        let wr = WatertightRay::new(origin, dir);
        !self
            .bvh
            .ray_traverse_miss(Self::traversal_ray(origin, dir, tmax), |_, slot| {
                let (v, _, _) = &self.tris[slot];
                if wr.intersect(v[0], v[1], v[2], tmin, tmax).is_some() {
                    0.0
                } else {
                    f32::INFINITY
                }
            })
    }
}

/// The closest hit by testing every triangle of the view: the reference for [`Bvh`].
#[must_use]
pub fn brute_closest_hit(
    view: &View<'_>,
    origin: DVec3,
    dir: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<Hit> {
    let wr = WatertightRay::new(origin, dir);
    let faces = view.scene().triangle_faces();
    let mut best: Option<Hit> = None;
    let mut limit = tmax;
    for t in 0..view.scene().triangles().len() as u32 {
        let v = view.triangle(t);
        if let Some(h) = wr.intersect(v[0], v[1], v[2], tmin, limit) {
            let cand = Hit {
                triangle: t,
                face: faces[t as usize],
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
