//! Ray queries over a view's triangles: an obvhs BVH2 (built by PLOC, Meister and Bittner
//! 2018) traversed with our own watertight triangle test.
//!
//! obvhs's bundled triangle test and its slab test on zero-thickness boxes lose rays through
//! shared edges (../shared/DEPENDENCIES.md section 4.4), so the BVH is built from AABBs padded
//! by 16 ulps of their largest coordinate, and every triangle test is the f64 watertight test
//! of [`crate::ray`] on the f64 view-space triangle. Single rays ([`Bvh::closest_hit`],
//! [`Bvh::any_hit`]) use obvhs's traversal; coherent pixel rays are cast in bundles (after
//! the frustum traversal of Reshetov, Soupikov and Hurley 2005): [`Bvh::leaves_in`]
//! traverses once per image block with the block's [`Frustum`] and collects the leaves it
//! can reach, sorted near to far; [`LeafList::filter`] narrows that list for sub-blocks; and
//! [`Bvh::closest_hit_in`] tests one ray against a list, stopping at the first leaf beyond
//! its nearest hit. Build O(n log n), query O(log n) expected.
//! Ties: among hits at exactly the same `t` the smallest face id wins (then the smallest
//! triangle index), so every query path and the brute-force loop ([`brute_closest_hit`])
//! return the same hit, bit for bit, whatever the traversal order.

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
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
    /// `fast_build` (what [`View::bvh`] uses).
    Fast,
    /// `medium_build`.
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
pub struct Bvh {
    bvh: Bvh2,
    // Triangles in BVH slot order: vertices, face id, scene triangle index.
    tris: Vec<([DVec3; 3], u32, u32)>,
    build_time: Duration,
}

impl std::fmt::Debug for Bvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bvh")
            .field("nodes", &self.bvh.nodes.len())
            .field("triangles", &self.tris.len())
            .field("build_time", &self.build_time)
            .finish()
    }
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
            obvhs::bvh2::builder::build_bvh2(&boxes, preset.params(), &mut Duration::default());
        let faces = view.scene().triangle_faces();
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| (verts[i as usize], faces[i as usize], i))
            .collect();
        Self {
            bvh,
            tris,
            build_time: start.elapsed(),
        }
    }

    /// Wall time the build took.
    #[must_use]
    pub fn build_time(&self) -> Duration {
        self.build_time
    }

    /// Number of nodes of the binary tree.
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
        let wr = WatertightRay::new(origin, dir);
        let mut best: Option<Hit> = None;
        let mut limit = tmax;
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(
            Self::traversal_ray(origin, dir, tmax),
            &mut hit,
            |_, slot| match self.test(&wr, slot, tmin, limit) {
                Some(cand) if cand.better_than(&best) => {
                    best = Some(cand);
                    limit = cand.t;
                    (cand.t as f32).next_up()
                }
                _ => f32::INFINITY,
            },
        );
        best
    }

    #[inline]
    fn test(&self, wr: &WatertightRay, slot: usize, tmin: f64, tmax: f64) -> Option<Hit> {
        let (v, face, tri) = &self.tris[slot];
        wr.intersect(v[0], v[1], v[2], tmin, tmax).map(|h| Hit {
            triangle: *tri,
            face: *face,
            t: h.t,
            u: h.u,
            v: h.v,
        })
    }

    /// Tests the triangles in BVH slots `slots` with `t` in `[tmin, limit]`, keeping the
    /// better hit in `best` (and its `t` in `limit`) by the tie rule.
    #[inline]
    fn test_leaf(
        &self,
        wr: &WatertightRay,
        slots: std::ops::Range<u32>,
        tmin: f64,
        limit: &mut f64,
        best: &mut Option<Hit>,
    ) {
        for slot in slots {
            if let Some(c) = self.test(wr, slot as usize, tmin, *limit)
                && c.better_than(best)
            {
                *limit = c.t;
                *best = Some(c);
            }
        }
    }

    /// Closest hits of a bundle of rays traversed together near to far, with occlusion:
    /// the rays come in groups, each inside its frustum (`groups[g] = (frustum, range of
    /// rays)`), and a node is skipped once it starts beyond the farthest current hit of every
    /// group whose frustum it meets. Writes `out[i]` for `rays[i]`; the same hits as
    /// [`Bvh::closest_hit`] per ray. Returns the number of leaves visited.
    pub fn closest_hits_ordered(
        &self,
        groups: &[(Frustum, std::ops::Range<usize>)],
        rays: &[(DVec3, DVec3)],
        tmin: f64,
        tmax: f64,
        out: &mut [Option<Hit>],
    ) -> usize {
        let nodes = &self.bvh.nodes;
        let mut limit: Vec<f64> = vec![tmax; rays.len()];
        let prepared: Vec<(WatertightRay, DVec3)> = rays
            .iter()
            .map(|&(o, d)| (WatertightRay::new(o, d), DVec3::ONE / d))
            .collect();
        for o in out.iter_mut() {
            *o = None;
        }
        // Farthest current limit per group.
        let mut bound: Vec<f64> = vec![tmax; groups.len()];
        // Each stacked node carries the groups whose frusta its parent met (a child's box lies
        // inside its parent's, so no other group can meet it).
        assert!(groups.len() <= 32, "at most 32 groups per bundle");
        let all: u32 = if groups.len() == 32 {
            u32::MAX
        } else {
            (1u32 << groups.len()) - 1
        };
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(64);
        let mut visited = 0;
        if !nodes.is_empty() {
            stack.push((0, all));
        }
        while let Some((n, parent_mask)) = stack.pop() {
            let node = &nodes[n as usize];
            let (lo, hi) = (node.aabb.min.as_dvec3(), node.aabb.max.as_dvec3());
            if -lo.z < tmin {
                continue;
            }
            let near = -hi.z;
            let mut mask = 0u32;
            let mut bits = parent_mask;
            while bits != 0 {
                let g = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if near <= bound[g] && groups[g].0.may_contain(lo, hi) {
                    mask |= 1 << g;
                }
            }
            if mask == 0 {
                continue;
            }
            if node.prim_count == 0 {
                // Visit the nearer child first: push it last.
                let (a, b) = (node.first_index, node.first_index + 1);
                let (na, nb) = (-nodes[a as usize].aabb.max.z, -nodes[b as usize].aabb.max.z);
                if na <= nb {
                    stack.push((b, mask));
                    stack.push((a, mask));
                } else {
                    stack.push((a, mask));
                    stack.push((b, mask));
                }
                continue;
            }
            visited += 1;
            let mut bits = mask;
            while bits != 0 {
                let g = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let range = &groups[g].1;
                for r in range.clone() {
                    if near > limit[r] {
                        continue;
                    }
                    let (o, d) = rays[r];
                    let (wr, inv) = &prepared[r];
                    if !slab(o, d, *inv, lo, hi, tmin, limit[r]) {
                        continue;
                    }
                    self.test_leaf(
                        wr,
                        node.first_index..node.first_index + node.prim_count,
                        tmin,
                        &mut limit[r],
                        &mut out[r],
                    );
                }
                bound[g] = range
                    .clone()
                    .map(|r| limit[r])
                    .fold(f64::NEG_INFINITY, f64::max);
            }
        }
        visited
    }

    /// The leaves of the BVH that a bundle of rays inside `frustum`, limited to depths in
    /// `[tmin, tmax]`, can reach, near to far (one traversal for the whole bundle).
    pub fn leaves_in(&self, frustum: &Frustum, tmin: f64, tmax: f64, out: &mut LeafList) {
        out.leaves.clear();
        let nodes = &self.bvh.nodes;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        if !nodes.is_empty() {
            stack.push(0);
        }
        while let Some(n) = stack.pop() {
            let node = &nodes[n as usize];
            let (lo, hi) = (node.aabb.min.as_dvec3(), node.aabb.max.as_dvec3());
            if -hi.z > tmax || -lo.z < tmin || !frustum.may_contain(lo, hi) {
                continue;
            }
            if node.prim_count > 0 {
                out.leaves.push(Leaf {
                    near: -hi.z,
                    lo,
                    hi,
                    first: node.first_index,
                    count: node.prim_count,
                });
            } else {
                stack.push(node.first_index + 1);
                stack.push(node.first_index);
            }
        }
        out.leaves
            .sort_unstable_by(|a, b| a.near.total_cmp(&b.near).then(a.first.cmp(&b.first)));
    }

    /// The closest hit of one ray among `leaves` (which must hold every leaf the ray can
    /// reach: [`Bvh::leaves_in`] for a frustum holding the ray, or [`LeafList::filter`] of
    /// such a list): the same hit as [`Bvh::closest_hit`]. Leaves are visited near to far
    /// until one starts beyond the nearest hit so far.
    #[must_use]
    pub fn closest_hit_in(
        &self,
        leaves: &LeafList,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
    ) -> Option<Hit> {
        let wr = WatertightRay::new(origin, dir);
        let inv = DVec3::ONE / dir;
        let mut best: Option<Hit> = None;
        let mut limit = tmax;
        for leaf in &leaves.leaves {
            if leaf.near > limit {
                break;
            }
            if !slab(origin, dir, inv, leaf.lo, leaf.hi, tmin, limit) {
                continue;
            }
            self.test_leaf(
                &wr,
                leaf.first..leaf.first + leaf.count,
                tmin,
                &mut limit,
                &mut best,
            );
        }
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

/// Does the ray hit box `[lo, hi]` for some `t` in `[tmin, tmax]`? Exact in the limit of
/// f64 rounding, which the boxes' 16-ulp f32 padding dwarfs; a zero direction component
/// tests the origin against that slab.
#[inline]
fn slab(o: DVec3, d: DVec3, inv: DVec3, lo: DVec3, hi: DVec3, tmin: f64, tmax: f64) -> bool {
    let (mut t0, mut t1) = (tmin, tmax);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return false;
            }
        } else {
            let (mut n, mut f) = ((lo[a] - o[a]) * inv[a], (hi[a] - o[a]) * inv[a]);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
    }
    t0 <= t1
}

/// A BVH leaf reached by a tile: its nearest depth, box and primitive slots.
#[derive(Debug, Clone, Copy)]
struct Leaf {
    near: f64,
    lo: DVec3,
    hi: DVec3,
    first: u32,
    count: u32,
}

/// BVH leaves in near-to-far order, as reached by a bundle of rays ([`Bvh::leaves_in`]).
#[derive(Debug, Default, Clone)]
pub struct LeafList {
    leaves: Vec<Leaf>,
}

impl LeafList {
    /// An empty list.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Number of leaves.
    #[must_use]
    pub fn len(&self) -> usize {
        self.leaves.len()
    }
    /// True when there is no leaf.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.leaves.is_empty()
    }
    /// The leaves of this list that `frustum` (inside the one this list was made for) may
    /// reach, keeping their order, into `out`.
    pub fn filter(&self, frustum: &Frustum, out: &mut LeafList) {
        out.leaves.clear();
        out.leaves.extend(
            self.leaves
                .iter()
                .filter(|l| frustum.may_contain(l.lo, l.hi)),
        );
    }
}

/// The region of space that the rays of one image tile sweep: four planes `n . p + c >= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    planes: [(DVec3, f64); 4],
}

impl Frustum {
    /// The frustum swept by rays whose origins and directions interpolate the four corner
    /// rays `corners` (in order around the tile), as pixel rays of a view do.
    #[must_use]
    pub fn from_corner_rays(corners: [(DVec3, DVec3); 4]) -> Self {
        let centre: DVec3 = corners.iter().map(|(o, d)| *o + *d).sum::<DVec3>() / 4.0;
        let planes = std::array::from_fn(|i| {
            let (oa, da) = corners[i];
            let (ob, db) = corners[(i + 1) % 4];
            // The plane through oa, oa + da and ob + db.
            let n = da.cross(ob + db - oa);
            let c = -n.dot(oa);
            if n.dot(centre) + c < 0.0 {
                (-n, -c)
            } else {
                (n, c)
            }
        });
        Self { planes }
    }

    /// False only when box `[lo, hi]` lies entirely outside (conservative).
    #[must_use]
    #[inline]
    pub fn may_contain(&self, lo: DVec3, hi: DVec3) -> bool {
        self.planes.iter().all(|&(n, c)| {
            let p = DVec3::new(
                if n.x >= 0.0 { hi.x } else { lo.x },
                if n.y >= 0.0 { hi.y } else { lo.y },
                if n.z >= 0.0 { hi.z } else { lo.z },
            );
            n.dot(p) + c >= 0.0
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
