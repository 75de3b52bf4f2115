//! Ray queries over any set of triangles: an obvhs BVH2 (built by PLOC, Meister and Bittner
//! 2018) traversed by our own code in f64 with our own watertight triangle test.
//!
//! obvhs's bundled triangle test and its slab test on zero-thickness boxes lose rays through
//! shared edges (../shared/DEPENDENCIES.md section 4.4), and its f32 rays lose rays from
//! far-away origins, so obvhs only builds the tree: every box is rounded outward to f32 (it
//! contains its f64 triangle exactly), scaled by a power of two when the coordinates would
//! not fit in f32, and tested in f64 with pbrt-v4's conservative slab test (the far distance
//! enlarged by `1 + 2 gamma(3)`, which covers the rounding of the distances and of the
//! reciprocal direction), so a box is never missed by a ray that touches it, from any origin;
//! every triangle test is the f64 watertight test of [`crate::ray`]. Single rays
//! ([`Bvh::closest_hit`], [`Bvh::occluded`]) traverse nearer child first; coherent pixel
//! rays are cast in bundles (after the frustum traversal of Reshetov, Soupikov and Hurley
//! 2005): [`Bvh::leaves_in`] traverses once per image block with the block's [`Frustum`]
//! and collects the leaves it can reach, sorted near to far; [`LeafList::filter`] narrows
//! that list for sub-blocks; [`Bvh::closest_hit_in`] tests one ray against a list;
//! [`Bvh::closest_hits_ordered`] traverses near to far for groups of rays with occlusion.
//! Build O(n log n), query O(log n) expected. Ties: among hits at exactly the same `t` the
//! smallest face id wins (then the smallest triangle index), so every query path and the
//! brute-force loop ([`TriangleSet::closest_hit_brute`]) return the same hit, bit for bit,
//! whatever the traversal order.

use std::sync::OnceLock;
use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::{Boundable, BvhBuildParams};
use rayon::prelude::*;

use crate::polygon::gamma;
use crate::ray::{SurfacePoint, TriangleHit, WatertightRay};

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
    /// `fast_build` (what [`crate::View::bvh`] uses).
    Fast,
    /// `medium_build`.
    Medium,
    /// `slow_build` (pre-splitting is ignored: we build from boxes).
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

/// Triangles in f64 with their face ids, in one space (view space for a [`crate::View`],
/// world space for a scene): what a [`Bvh`] is built over. Triangle `i` is the `i`-th
/// pushed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleSet {
    /// Vertices of each triangle.
    pub vertices: Vec<[DVec3; 3]>,
    /// Face id of each triangle.
    pub faces: Vec<u32>,
}

impl TriangleSet {
    /// The triangles of a scene's shared triangulation, in world space (f32 positions
    /// widened to f64, exactly), in scene triangle order.
    #[must_use]
    pub fn of_scene(scene: &crate::Scene) -> Self {
        let pos = scene.positions();
        Self {
            vertices: scene
                .triangles()
                .iter()
                .map(|t| t.map(|i| pos[i as usize].as_dvec3()))
                .collect(),
            faces: scene.triangle_faces().to_vec(),
        }
    }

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

    /// The closest hit by testing every triangle: the reference for [`Bvh`] (the same hit,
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

#[derive(Clone, Copy)]
struct BoxPrim(Aabb);

impl Boundable for BoxPrim {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

/// The largest f32 not above `x` (beyond the f32 range: `f32::MAX` above, -inf below).
#[inline]
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The smallest f32 not below `x` (beyond the f32 range: inf above, `-f32::MAX` below).
#[inline]
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// The box of `v` scaled by `scale`, rounded outward to f32: it contains the scaled
/// triangle exactly.
fn outward_box(v: &[DVec3; 3], scale: f64) -> Aabb {
    let lo = v[0].min(v[1]).min(v[2]) * scale;
    let hi = v[0].max(v[1]).max(v[2]) * scale;
    Aabb::new(
        Vec3A::new(f32_down(lo.x), f32_down(lo.y), f32_down(lo.z)),
        Vec3A::new(f32_up(hi.x), f32_up(hi.y), f32_up(hi.z)),
    )
}

/// The power of two that brings every coordinate of `tris` below a sixteenth of f32::MAX
/// (1 for ordinary scenes).
fn box_scale(tris: &[[DVec3; 3]]) -> f64 {
    let m = tris
        .iter()
        .flat_map(|t| t.iter())
        .map(|p| p.abs().max_element())
        .fold(0.0f64, f64::max);
    let limit = f64::from(f32::MAX) / 16.0;
    let mut scale = 1.0;
    while m * scale > limit {
        scale *= 0.5f64.powi(16);
    }
    scale
}

/// A fixed stack of node indices that spills to the heap when a tree is deeper than usual.
struct NodeStack {
    fixed: [(u32, f64); 64],
    len: usize,
    spill: Vec<(u32, f64)>,
}

impl NodeStack {
    #[inline]
    fn new() -> Self {
        Self {
            fixed: [(0, 0.0); 64],
            len: 0,
            spill: Vec::new(),
        }
    }
    #[inline]
    fn push(&mut self, n: u32, t: f64) {
        if self.len < self.fixed.len() {
            self.fixed[self.len] = (n, t);
            self.len += 1;
        } else {
            self.spill.push((n, t));
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<(u32, f64)> {
        if let Some(x) = self.spill.pop() {
            return Some(x);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.fixed[self.len])
    }
}

/// A BVH over a [`TriangleSet`].
pub struct Bvh {
    bvh: Bvh2,
    // Triangles in BVH slot order: vertices, face id, triangle index.
    tris: Vec<([DVec3; 3], u32, u32)>,
    // Slot of each triangle index.
    slot_of: Vec<u32>,
    // Node boxes hold coordinates times `scale` (a power of two); `inv_scale` undoes it.
    inv_scale: f64,
    build_time: Duration,
    // Projected bounds of the triangles for primary rays, built on first use.
    primary: [OnceLock<PrimaryBounds>; 2],
    // Unique per build, so that bounds are only ever used with the tree they index.
    id: u64,
}

/// The next [`Bvh`] id.
static NEXT_BVH_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl std::fmt::Debug for Bvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bvh")
            .field("nodes", &self.bvh.nodes.len())
            .field("triangles", &self.tris.len())
            .field("scale", &(1.0 / self.inv_scale))
            .field("build_time", &self.build_time)
            .finish()
    }
}

impl Bvh {
    /// Builds the BVH of `set` with a preset.
    #[must_use]
    pub fn build(set: &TriangleSet, preset: BuildPreset) -> Self {
        let start = std::time::Instant::now();
        let scale = box_scale(&set.vertices);
        let boxes: Vec<BoxPrim> = set
            .vertices
            .iter()
            .map(|v| BoxPrim(outward_box(v, scale)))
            .collect();
        let bvh =
            obvhs::bvh2::builder::build_bvh2(&boxes, preset.params(), &mut Duration::default());
        let tris: Vec<_> = bvh
            .primitive_indices
            .iter()
            .map(|&i| (set.vertices[i as usize], set.faces[i as usize], i))
            .collect();
        let mut slot_of = vec![0u32; set.len()];
        for (slot, t) in tris.iter().enumerate() {
            slot_of[t.2 as usize] = slot as u32;
        }
        Self {
            bvh,
            tris,
            slot_of,
            inv_scale: 1.0 / scale,
            build_time: start.elapsed(),
            primary: [OnceLock::new(), OnceLock::new()],
            id: NEXT_BVH_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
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

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The box of node `n` in the triangles' own coordinates.
    #[inline]
    fn node_box(&self, n: &obvhs::bvh2::node::Bvh2Node) -> (DVec3, DVec3) {
        let (lo, hi) = (n.aabb.min.as_dvec3(), n.aabb.max.as_dvec3());
        if self.inv_scale == 1.0 {
            (lo, hi)
        } else {
            (lo * self.inv_scale, hi * self.inv_scale)
        }
    }

    /// Single-ray traversal, nearer child first: calls `leaf(slots, &mut tmax)` for every
    /// leaf whose box the ray meets within `[tmin, tmax]` (tmax as the callback last set
    /// it); stops when the callback returns true.
    #[inline]
    fn traverse(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        mut tmax: f64,
        mut leaf: impl FnMut(std::ops::Range<u32>, &mut f64) -> bool,
    ) {
        let nodes = &self.bvh.nodes;
        if nodes.is_empty() {
            return;
        }
        let inv = DVec3::ONE / dir;
        let mut stack = NodeStack::new();
        let (lo, hi) = self.node_box(&nodes[0]);
        let Some(t0) = slab_entry(origin, dir, inv, lo, hi, tmin, tmax) else {
            return;
        };
        stack.push(0, t0);
        while let Some((n, entry)) = stack.pop() {
            if entry > tmax * (1.0 + 2.0 * gamma(3)) {
                continue;
            }
            let node = &nodes[n as usize];
            if node.prim_count > 0 {
                if leaf(
                    node.first_index..node.first_index + node.prim_count,
                    &mut tmax,
                ) {
                    return;
                }
                continue;
            }
            let (a, b) = (node.first_index, node.first_index + 1);
            let (alo, ahi) = self.node_box(&nodes[a as usize]);
            let (blo, bhi) = self.node_box(&nodes[b as usize]);
            let ta = slab_entry(origin, dir, inv, alo, ahi, tmin, tmax);
            let tb = slab_entry(origin, dir, inv, blo, bhi, tmin, tmax);
            match (ta, tb) {
                (Some(ta), Some(tb)) => {
                    // Nearer on top.
                    if ta <= tb {
                        stack.push(b, tb);
                        stack.push(a, ta);
                    } else {
                        stack.push(a, ta);
                        stack.push(b, tb);
                    }
                }
                (Some(ta), None) => stack.push(a, ta),
                (None, Some(tb)) => stack.push(b, tb),
                (None, None) => {}
            }
        }
    }

    /// The closest hit with `t` in `[tmin, tmax]` (ties: smallest face id, then smallest
    /// triangle index), from any origin.
    #[must_use]
    pub fn closest_hit(&self, origin: DVec3, dir: DVec3, tmin: f64, tmax: f64) -> Option<Hit> {
        self.closest_hit_excluding(origin, dir, tmin, tmax, None)
    }

    /// [`Bvh::closest_hit`], ignoring the triangles of face `exclude` (for example the face
    /// a ray leaves, where offsetting its origin ([`SurfacePoint::spawn_origin`]) is not
    /// wanted).
    #[must_use]
    pub fn closest_hit_excluding(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        exclude: Option<u32>,
    ) -> Option<Hit> {
        let wr = WatertightRay::new(origin, dir);
        let mut best: Option<Hit> = None;
        self.traverse(origin, dir, tmin, tmax, |slots, limit| {
            self.test_leaf(&wr, slots, tmin, limit, &mut best, exclude);
            false
        });
        best
    }

    /// True when anything (other than face `exclude`) is hit with `t` in `[tmin, tmax]`:
    /// shadow rays; stops at the first hit found.
    #[must_use]
    pub fn occluded(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        exclude: Option<u32>,
    ) -> bool {
        let wr = WatertightRay::new(origin, dir);
        let mut hit = false;
        self.traverse(origin, dir, tmin, tmax, |slots, _| {
            for slot in slots {
                let (v, face, _) = &self.tris[slot as usize];
                if Some(*face) != exclude && wr.intersect(v[0], v[1], v[2], tmin, tmax).is_some() {
                    hit = true;
                    return true;
                }
            }
            false
        });
        hit
    }

    /// Every hit with `t` in `[tmin, tmax]`, in no particular order: `f` is called once for
    /// each triangle the ray meets (a ray through a shared edge may meet both triangles).
    pub fn all_hits(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        mut f: impl FnMut(Hit),
    ) {
        let wr = WatertightRay::new(origin, dir);
        self.traverse(origin, dir, tmin, tmax, |slots, _| {
            for slot in slots {
                if let Some(h) = self.test(&wr, slot as usize, tmin, tmax) {
                    f(h);
                }
            }
            false
        });
    }

    /// The surface point of a hit found in this BVH: the point from its barycentrics, its
    /// error bound and the geometric normal, for spawning rays ([`SurfacePoint`]).
    #[must_use]
    pub fn surface(&self, hit: &Hit) -> SurfacePoint {
        // The triangle's vertices: find its slot (triangle indices are stored per slot).
        let v = self.vertices_of(hit.triangle);
        hit.triangle_hit().surface(v)
    }

    /// Vertices of triangle `t` of the set this BVH was built from.
    #[must_use]
    pub fn vertices_of(&self, t: u32) -> [DVec3; 3] {
        self.tris[self.slot_of[t as usize] as usize].0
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

    /// Tests the triangles in BVH slots `slots` (but those of face `exclude`) with `t` in
    /// `[tmin, limit]`, keeping the better hit in `best` (and its `t` in `limit`) by the tie
    /// rule.
    #[inline]
    fn test_leaf(
        &self,
        wr: &WatertightRay,
        slots: std::ops::Range<u32>,
        tmin: f64,
        limit: &mut f64,
        best: &mut Option<Hit>,
        exclude: Option<u32>,
    ) {
        for slot in slots {
            if exclude.is_some_and(|f| self.tris[slot as usize].1 == f) {
                continue;
            }
            if let Some(c) = self.test(wr, slot as usize, tmin, *limit)
                && c.better_than(best)
            {
                *limit = c.t;
                *best = Some(c);
            }
        }
    }

    /// [`Bvh::closest_hits_ordered`] for perspective pixel rays from the eye, every group a
    /// grid: the traversal reads only the paired node records of [`PrimaryBounds`] (the
    /// projected rectangle against each group's keys, the depth range against the hits so
    /// far), 32 bytes a node with siblings in one cache line, never the BVH's own nodes. The
    /// same decisions as the general loop, each at least as conservative (f32 depths rounded
    /// outward), so the same hits.
    #[allow(clippy::too_many_arguments)]
    fn primary_hits_ordered(
        &self,
        groups: &[RayGroup],
        pairs: &[NodePair],
        bounds: &PrimaryBounds,
        grids: &[Option<RayGrid>],
        key_rects: &[Option<[f64; 4]>],
        prepared: &[(WatertightRay, DVec3, Option<[f64; 2]>)],
        tmin: f64,
        mut limit: Vec<f64>,
        bound: &mut [f64],
        out: &mut [Option<Hit>],
    ) -> TraversalStats {
        let all: u32 = if groups.len() == 32 {
            u32::MAX
        } else {
            (1u32 << groups.len()) - 1
        };
        let mut stats = TraversalStats::default();
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(64);
        stack.push((0, all));
        while let Some((n, parent_mask)) = stack.pop() {
            stats.nodes += 1;
            let node = PrimaryBounds::pair_node(pairs, n);
            if f64::from(node.far) < tmin {
                stats.outside += 1;
                continue;
            }
            let near = f64::from(node.near);
            let (mask, occluded) = group_mask(parent_mask, near, bound, |g| {
                key_rects[g].is_some_and(|k| rects_overlap(k, node.rect))
            });
            if mask == 0 {
                stats.skipped(occluded);
                continue;
            }
            if node.count == 0 {
                // Visit the nearer child first: push it last (siblings share a line).
                let (a, b) = (node.first, node.first + 1);
                let (na, nb) = (
                    PrimaryBounds::pair_node(pairs, a).near,
                    PrimaryBounds::pair_node(pairs, b).near,
                );
                push_nearer_last(&mut stack, (a, na), (b, nb), mask);
                continue;
            }
            stats.leaves += 1;
            let mut bits = mask;
            while bits != 0 {
                let g = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let range = groups[g].rays.clone();
                let grid = grids[g].as_ref().expect("every group is a grid here");
                self.test_leaf_grid(
                    node.first..node.first + node.count,
                    bounds,
                    grid,
                    near,
                    tmin,
                    &prepared[range.clone()],
                    &mut limit[range.clone()],
                    &mut out[range.clone()],
                    &mut stats,
                );
                bound[g] = limit[range]
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
            }
        }
        stats
    }

    /// [`Bvh::test_leaf`] (no exclusion) for a primary ray with its key in `key`: triangles
    /// whose projected bounds leave the key out are rejected before the full test (they
    /// cannot be hit: [`PrimaryBounds`]).
    #[inline]
    fn test_leaf_keyed(
        &self,
        wr: &WatertightRay,
        slots: std::ops::Range<u32>,
        tmin: f64,
        limit: &mut f64,
        best: &mut Option<Hit>,
        key: Option<(&PrimaryBounds, [f64; 2])>,
    ) {
        let Some((bounds, [kx, ky])) = key else {
            self.test_leaf(wr, slots, tmin, limit, best, None);
            return;
        };
        for slot in slots {
            let r = bounds.rects[slot as usize];
            if kx < f64::from(r[0])
                || kx > f64::from(r[2])
                || ky < f64::from(r[1])
                || ky > f64::from(r[3])
            {
                continue;
            }
            if let Some(c) = self.test(wr, slot as usize, tmin, *limit)
                && c.better_than(best)
            {
                *limit = c.t;
                *best = Some(c);
            }
        }
    }

    /// Tests the triangles in BVH slots `slots` against a grid of primary rays: each
    /// triangle's projected rectangle selects the grid's columns and rows it can reach (eight
    /// comparisons for up to 16 rays), and only those rays run the full test. Rays whose
    /// current hit is nearer than `near` (the leaf's nearest depth) are left out. The same
    /// hits as testing every ray against every triangle.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn test_leaf_grid<P: PreparedRay>(
        &self,
        slots: std::ops::Range<u32>,
        bounds: &PrimaryBounds,
        grid: &RayGrid,
        near: f64,
        tmin: f64,
        prepared: &[P],
        limit: &mut [f64],
        out: &mut [Option<Hit>],
        stats: &mut TraversalStats,
    ) {
        let (cols, rows) = (grid.cols, grid.rows);
        for slot in slots {
            stats.rect_tests += 1;
            let r = bounds.rects[slot as usize];
            let (x0, y0, x1, y1) = (
                f64::from(r[0]),
                f64::from(r[1]),
                f64::from(r[2]),
                f64::from(r[3]),
            );
            let mut cm = 0u32;
            for c in 0..cols {
                cm |= u32::from(grid.xs[c] >= x0 && grid.xs[c] <= x1) << c;
            }
            if cm == 0 {
                continue;
            }
            let mut rm = 0u32;
            for row in 0..rows {
                rm |= u32::from(grid.ys[row] >= y0 && grid.ys[row] <= y1) << row;
            }
            while rm != 0 {
                let row = rm.trailing_zeros() as usize;
                rm &= rm - 1;
                let mut bits = cm;
                while bits != 0 {
                    let c = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let i = row * cols + c;
                    if near > limit[i] {
                        continue;
                    }
                    stats.triangle_tests += 1;
                    if let Some(h) = self.test(prepared[i].ray(), slot as usize, tmin, limit[i])
                        && h.better_than(&out[i])
                    {
                        limit[i] = h.t;
                        out[i] = Some(h);
                    }
                }
            }
        }
    }

    /// Closest hits of a block of primary rays among `leaves` (as [`Bvh::closest_hit_in`]
    /// for each ray): `rays` row-major with `cols` columns. When the rays form a grid of
    /// primary rays for `primary` (every ray of a column shares its key's x, of a row its
    /// y: pixel rays do), each leaf's triangles are tested only against the rays their
    /// projected rectangles can reach ([`PrimaryBounds`]); otherwise ray by ray. Writes
    /// `out[i]` for `rays[i]`; the same hits as [`Bvh::closest_hit_in`], under the same
    /// condition (the leaves' depths bound the ray parameter: `|dir.z| <= 1`, as pixel rays,
    /// whose parameter is the view depth, have). `primary` is used only when it is this
    /// tree's ([`Bvh::primary_bounds`]). The counters stay zero when the rays are no grid.
    ///
    /// # Panics
    /// When `out` is shorter than `rays`.
    #[allow(clippy::too_many_arguments)]
    pub fn closest_hits_in(
        &self,
        leaves: &LeafList,
        rays: &[(DVec3, DVec3)],
        cols: usize,
        tmin: f64,
        tmax: f64,
        primary: Option<&PrimaryBounds>,
        out: &mut [Option<Hit>],
    ) -> TraversalStats {
        assert!(out.len() >= rays.len(), "one output per ray");
        let primary = primary.filter(|p| p.bvh == self.id);
        let mut stats = TraversalStats::default();
        let grid = primary.and_then(|p| {
            let keys: Vec<(WatertightRay, Option<[f64; 2]>)> = rays
                .iter()
                .map(|&(o, d)| (WatertightRay::new(o, d), p.key(o, d)))
                .collect();
            RayGrid::of(&keys, cols, |k: &(_, _)| k.1).map(|g| (p, g, keys))
        });
        let Some((bounds, grid, keys)) = grid else {
            for (i, &(o, d)) in rays.iter().enumerate() {
                out[i] = self.closest_hit_in(leaves, o, d, tmin, tmax, primary);
            }
            return stats;
        };
        let out = &mut out[..rays.len()];
        out.fill(None);
        let mut limit = vec![tmax; rays.len()];
        let mut farthest = tmax;
        for leaf in &leaves.leaves {
            if leaf.near > farthest {
                break;
            }
            stats.leaves += 1;
            self.test_leaf_grid(
                leaf.first..leaf.first + leaf.count,
                bounds,
                &grid,
                leaf.near,
                tmin,
                &keys,
                &mut limit,
                out,
                &mut stats,
            );
            farthest = limit.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        }
        stats
    }

    /// The projected bounds of the triangles for primary rays ([`PrimaryBounds`]), for a
    /// BVH over view-space triangles: of perspective rays from the eye when `perspective`,
    /// of orthographic rays along -z otherwise. Built on first use (in parallel) and kept:
    /// make the first call outside rayon jobs that may need it too (as for
    /// [`crate::View::bvh`]).
    pub fn primary_bounds(&self, perspective: bool) -> &PrimaryBounds {
        self.primary[usize::from(perspective)].get_or_init(|| PrimaryBounds {
            bvh: self.id,
            perspective,
            rects: self
                .tris
                .par_iter()
                .map(|(v, _, _)| PrimaryBounds::rect(v, perspective))
                .collect(),
            // A node's box holds its triangles, so its projected corners bound theirs (the
            // projection is monotone along each axis over a box in front of the eye).
            nodes: self
                .bvh
                .nodes
                .par_iter()
                .map(|n| {
                    let (lo, hi) = self.node_box(n);
                    let corners: [DVec3; 8] = std::array::from_fn(|i| {
                        DVec3::new(
                            if i & 1 == 0 { lo.x } else { hi.x },
                            if i & 2 == 0 { lo.y } else { hi.y },
                            if i & 4 == 0 { lo.z } else { hi.z },
                        )
                    });
                    PrimaryBounds::rect(&corners, perspective)
                })
                .collect(),
            pairs: perspective.then(|| self.primary_pairs()).flatten(),
        })
    }

    /// The paired node records of [`PrimaryBounds`] (perspective), or None when some
    /// node's children do not start at an odd index.
    fn primary_pairs(&self) -> Option<Vec<NodePair>> {
        let nodes = &self.bvh.nodes;
        if nodes
            .iter()
            .any(|n| n.prim_count == 0 && n.first_index % 2 == 0)
        {
            return None;
        }
        let mut pairs = vec![NodePair::default(); nodes.len().div_ceil(2) + 1];
        for (i, n) in nodes.iter().enumerate() {
            let (lo, hi) = self.node_box(n);
            // Rays from the eye: origin extent 0 in the slack ([`depth_pad`]).
            let pad = depth_pad(lo, hi, 0.0);
            let corners: [DVec3; 8] = std::array::from_fn(|c| {
                DVec3::new(
                    if c & 1 == 0 { lo.x } else { hi.x },
                    if c & 2 == 0 { lo.y } else { hi.y },
                    if c & 4 == 0 { lo.z } else { hi.z },
                )
            });
            let k = i + 1;
            pairs[k / 2].0[k % 2] = PrimaryNode {
                rect: PrimaryBounds::rect(&corners, true),
                near: f32_down(-hi.z - pad),
                far: f32_up(-lo.z + pad),
                first: n.first_index,
                count: n.prim_count,
            };
        }
        Some(pairs)
    }

    /// Closest hits of a bundle of rays traversed together near to far, with occlusion:
    /// the rays come in groups, each inside its frustum (`groups[g] = (frustum, range of
    /// rays)`), and a node is skipped once it starts beyond the farthest current hit of every
    /// group whose frustum it meets. Writes `out[i]` for `rays[i]`; the same hits as
    /// [`Bvh::closest_hit`] per ray. Returns what the traversal did.
    ///
    /// # Panics
    /// When there are more than 32 groups, or `out` is shorter than `rays`.
    pub fn closest_hits_ordered(
        &self,
        groups: &[RayGroup],
        rays: &[(DVec3, DVec3)],
        tmin: f64,
        tmax: f64,
        out: &mut [Option<Hit>],
        primary: Option<&PrimaryBounds>,
    ) -> TraversalStats {
        let nodes = &self.bvh.nodes;
        let primary = primary.filter(|p| p.bvh == self.id);
        let mut limit: Vec<f64> = vec![tmax; rays.len()];
        let prepared: Vec<(WatertightRay, DVec3, Option<[f64; 2]>)> = rays
            .iter()
            .map(|&(o, d)| {
                (
                    WatertightRay::new(o, d),
                    DVec3::ONE / d,
                    primary.and_then(|p| p.key(o, d)),
                )
            })
            .collect();
        for o in out.iter_mut() {
            *o = None;
        }
        // Farthest current limit per group.
        let mut bound: Vec<f64> = vec![tmax; groups.len()];
        let grids: Vec<Option<RayGrid>> = groups
            .iter()
            .map(|g| {
                primary.and_then(|_| {
                    RayGrid::of(&prepared[g.rays.clone()], g.cols, |p: &(_, _, _)| p.2)
                })
            })
            .collect();
        // Each grid's keys as a rectangle, met by a node exactly when the node's projected
        // rectangle overlaps it (four comparisons in place of four planes).
        let key_rects: Vec<Option<[f64; 4]>> = grids
            .iter()
            .map(|g| g.as_ref().map(RayGrid::rect))
            .collect();
        let node_rects = primary.map(|p| &p.nodes[..]);
        if let Some(p) = primary
            && let Some(pairs) = &p.pairs
            && key_rects.iter().all(Option::is_some)
            && groups.len() <= 32
            && rays.iter().all(|(o, d)| *o == DVec3::ZERO && d.z == -1.0)
            && !self.bvh.nodes.is_empty()
        {
            return self.primary_hits_ordered(
                groups, pairs, p, &grids, &key_rects, &prepared, tmin, limit, &mut bound, out,
            );
        }
        // Each stacked node carries the groups whose frusta its parent met (a child's box lies
        // inside its parent's, so no other group can meet it).
        assert!(groups.len() <= 32, "at most 32 groups per bundle");
        let all: u32 = if groups.len() == 32 {
            u32::MAX
        } else {
            (1u32 << groups.len()) - 1
        };
        let origin_extent = rays
            .iter()
            .map(|(o, _)| o.abs().max_element())
            .fold(0.0, f64::max);
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(64);
        let mut stats = TraversalStats::default();
        if !nodes.is_empty() {
            stack.push((0, all));
        }
        while let Some((n, parent_mask)) = stack.pop() {
            stats.nodes += 1;
            let node = &nodes[n as usize];
            let (lo, hi) = self.node_box(node);
            let pad = depth_pad(lo, hi, origin_extent);
            if -lo.z + pad < tmin {
                stats.outside += 1;
                continue;
            }
            let near = -hi.z - pad;
            let (mask, occluded) = group_mask(parent_mask, near, &bound, |g| {
                match (key_rects[g], node_rects) {
                    (Some(k), Some(nr)) => rects_overlap(k, nr[n as usize]),
                    _ => groups[g].frustum.may_contain(lo, hi),
                }
            });
            if mask == 0 {
                stats.skipped(occluded);
                continue;
            }
            if node.prim_count == 0 {
                // Visit the nearer child first: push it last.
                let (a, b) = (node.first_index, node.first_index + 1);
                let (na, nb) = (-nodes[a as usize].aabb.max.z, -nodes[b as usize].aabb.max.z);
                push_nearer_last(&mut stack, (a, na), (b, nb), mask);
                continue;
            }
            stats.leaves += 1;
            let (lo_p, hi_p) = (lo - DVec3::splat(pad), hi + DVec3::splat(pad));
            let mut bits = mask;
            while bits != 0 {
                let g = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let range = &groups[g].rays;
                if let (Some(grid), Some(bounds)) = (&grids[g], primary) {
                    self.test_leaf_grid(
                        node.first_index..node.first_index + node.prim_count,
                        bounds,
                        grid,
                        near,
                        tmin,
                        &prepared[range.clone()],
                        &mut limit[range.clone()],
                        &mut out[range.clone()],
                        &mut stats,
                    );
                    bound[g] = limit[range.clone()]
                        .iter()
                        .copied()
                        .fold(f64::NEG_INFINITY, f64::max);
                    continue;
                }
                for r in range.clone() {
                    if near > limit[r] {
                        continue;
                    }
                    let (o, d) = rays[r];
                    let (wr, inv, key) = &prepared[r];
                    if !slab(o, d, *inv, lo_p, hi_p, tmin, limit[r]) {
                        continue;
                    }
                    stats.triangle_tests += u64::from(node.prim_count);
                    self.test_leaf_keyed(
                        wr,
                        node.first_index..node.first_index + node.prim_count,
                        tmin,
                        &mut limit[r],
                        &mut out[r],
                        primary.zip(*key),
                    );
                }
                bound[g] = range
                    .clone()
                    .map(|r| limit[r])
                    .fold(f64::NEG_INFINITY, f64::max);
            }
        }
        stats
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
            let (lo, hi) = self.node_box(node);
            let pad = depth_pad(lo, hi, frustum.origin_extent);
            if -hi.z - pad > tmax || -lo.z + pad < tmin || !frustum.may_contain(lo, hi) {
                continue;
            }
            if node.prim_count > 0 {
                out.leaves.push(Leaf {
                    near: -hi.z - pad,
                    lo: lo - DVec3::splat(pad),
                    hi: hi + DVec3::splat(pad),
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
        primary: Option<&PrimaryBounds>,
    ) -> Option<Hit> {
        let wr = WatertightRay::new(origin, dir);
        let inv = DVec3::ONE / dir;
        let primary = primary.filter(|p| p.bvh == self.id);
        let key = primary.and_then(|p| p.key(origin, dir).map(|k| (p, k)));
        let mut best: Option<Hit> = None;
        let mut limit = tmax;
        for leaf in &leaves.leaves {
            if leaf.near > limit {
                break;
            }
            if !slab(origin, dir, inv, leaf.lo, leaf.hi, tmin, limit) {
                continue;
            }
            self.test_leaf_keyed(
                &wr,
                leaf.first..leaf.first + leaf.count,
                tmin,
                &mut limit,
                &mut best,
                key,
            );
        }
        best
    }
}

impl Bvh {
    /// Whether anything (other than face `exclude`) is hit with `t` in `[tmin, tmax]` among
    /// `leaves` (which must hold every leaf the ray can reach: [`Bvh::leaves_in`] for a
    /// frustum holding the ray, whose origin extent covers the ray's origin): the same answer
    /// as [`Bvh::occluded`], for bundles of shadow rays ([`Frustum::toward_point`],
    /// [`Frustum::along`]). Stops at the first hit.
    #[must_use]
    pub fn occluded_in(
        &self,
        leaves: &LeafList,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        exclude: Option<u32>,
    ) -> bool {
        self.occluded_in_front(leaves, origin, dir, tmin, tmax, exclude, None)
    }

    /// [`Bvh::occluded_in`] for a ray leaving a surface: `plane`, a unit normal with
    /// `plane . dir > 0` (the surface's own, turned to the side the ray goes), skips leaves
    /// and triangles lying wholly behind the plane through `origin` by more than 1e-9 of
    /// their distance to it, which no point `origin + t dir` with `t >= 0` can reach (the
    /// margin is far beyond the triangle test's rounding, so the answer is the same).
    #[must_use]
    #[allow(clippy::too_many_arguments)]
    pub fn occluded_in_front(
        &self,
        leaves: &LeafList,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        exclude: Option<u32>,
        plane: Option<DVec3>,
    ) -> bool {
        let wr = WatertightRay::new(origin, dir);
        let inv = DVec3::ONE / dir;
        let behind = |p: DVec3, m: DVec3| -> bool {
            let d = p - origin;
            m.dot(d) < -1e-9 * d.abs().max_element()
        };
        leaves.leaves.iter().any(|leaf| {
            if let Some(m) = plane {
                // The box corner farthest along the normal.
                let c = DVec3::new(
                    if m.x >= 0.0 { leaf.hi.x } else { leaf.lo.x },
                    if m.y >= 0.0 { leaf.hi.y } else { leaf.lo.y },
                    if m.z >= 0.0 { leaf.hi.z } else { leaf.lo.z },
                );
                if behind(c, m) {
                    return false;
                }
            }
            slab(origin, dir, inv, leaf.lo, leaf.hi, tmin, tmax)
                && (leaf.first..leaf.first + leaf.count).any(|slot| {
                    let (v, face, _) = &self.tris[slot as usize];
                    if Some(*face) == exclude {
                        return false;
                    }
                    if let Some(m) = plane
                        && v.iter().all(|&p| behind(p, m))
                    {
                        return false;
                    }
                    wr.intersect(v[0], v[1], v[2], tmin, tmax).is_some()
                })
        })
    }
}

/// Where the ray enters box `[lo, hi]` within `[tmin, tmax]`, or None when it misses it.
/// Conservative for any origin: the box is first widened by `gamma(8)` of its largest
/// coordinate relative to the origin, which covers the rounding of the watertight triangle
/// test (its inside decisions and its `t`, both accurate to a few ulps of the vertices'
/// coordinates relative to the origin: pbrt-v4, section 6.8.4); then, as pbrt-v4's
/// `Bounds3::IntersectP`, the exit distance is enlarged by `1 + 2 gamma(3)`, which covers
/// the rounding of `lo - o`, of the reciprocal direction and of their product. So no ray
/// that the triangle test would find in the box is rejected; a zero direction component
/// tests the origin against that slab.
#[inline]
fn slab_entry(
    o: DVec3,
    d: DVec3,
    inv: DVec3,
    lo: DVec3,
    hi: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<f64> {
    // The box widened by the watertight test's rounding relative to the origin: a ray the
    // rounded triangle test would count as a hit, or whose computed t falls a little short
    // of the exact one, still enters it.
    let m = (lo - o).abs().max((hi - o).abs()).max_element();
    let pad = DVec3::splat(m * gamma(8));
    slab_entry_padded(o, d, inv, lo - pad, hi + pad, tmin, tmax)
}

/// [`slab_entry`] for a box already widened by the triangle test's rounding (by
/// [`depth_pad`] for rays whose origins it covers).
#[inline]
fn slab_entry_padded(
    o: DVec3,
    d: DVec3,
    inv: DVec3,
    lo: DVec3,
    hi: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<f64> {
    let (mut t0, mut t1) = (tmin, tmax);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
        } else {
            let (mut n, mut f) = ((lo[a] - o[a]) * inv[a], (hi[a] - o[a]) * inv[a]);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            t0 = t0.max(n);
            t1 = t1.min(f * (1.0 + 2.0 * gamma(3)));
        }
    }
    (t0 <= t1 * (1.0 + 2.0 * gamma(3))).then_some(t0)
}

/// The groups of `parent_mask` that a node starting at depth `near` serves in a bundle
/// traversal: those whose farthest hit so far (`bound`) it does not start beyond and that
/// `meets` it; and whether some group dropped it for depth alone (occlusion).
#[inline]
fn group_mask(
    parent_mask: u32,
    near: f64,
    bound: &[f64],
    meets: impl Fn(usize) -> bool,
) -> (u32, bool) {
    let (mut mask, mut occluded) = (0u32, false);
    let mut bits = parent_mask;
    while bits != 0 {
        let g = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        if near > bound[g] {
            occluded = true;
        } else if meets(g) {
            mask |= 1 << g;
        }
    }
    (mask, occluded)
}

/// Does key rectangle `k` (f64) overlap projected rectangle `r` (f32), both `[x0, y0, x1,
/// y1]` with closed sides?
#[inline]
fn rects_overlap(k: [f64; 4], r: [f32; 4]) -> bool {
    k[2] >= f64::from(r[0])
        && k[0] <= f64::from(r[2])
        && k[3] >= f64::from(r[1])
        && k[1] <= f64::from(r[3])
}

/// Pushes two children of a bundle traversal so that the nearer (by the depth given with
/// each) is popped first; ties keep `a` first.
#[inline]
fn push_nearer_last<T: PartialOrd>(
    stack: &mut Vec<(u32, u32)>,
    (a, na): (u32, T),
    (b, nb): (u32, T),
    mask: u32,
) {
    if na <= nb {
        stack.push((b, mask));
        stack.push((a, mask));
    } else {
        stack.push((a, mask));
        stack.push((b, mask));
    }
}

/// Does the ray meet box `[lo, hi]`, already widened ([`depth_pad`]), for some `t` in
/// `[tmin, tmax]`? ([`slab_entry_padded`].)
#[inline]
fn slab(o: DVec3, d: DVec3, inv: DVec3, lo: DVec3, hi: DVec3, tmin: f64, tmax: f64) -> bool {
    slab_entry_padded(o, d, inv, lo, hi, tmin, tmax).is_some()
}

/// The slack of box `[lo, hi]` for rays whose origins lie within `origin_extent` of the
/// coordinate origin: the triangle test is accurate to a few ulps of the vertices'
/// coordinates relative to the ray origin (at most their magnitude plus the origin's), so a
/// box widened by this on every side holds every hit the test can report, and a depth cull
/// is made only beyond it.
#[inline]
fn depth_pad(lo: DVec3, hi: DVec3, origin_extent: f64) -> f64 {
    gamma(8) * (lo.abs().max(hi.abs()).max_element() + origin_extent)
}

/// What a bundle traversal did ([`Bvh::closest_hits_ordered`], [`Bvh::closest_hits_in`]):
/// the counters that show what was skipped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Nodes taken from the stack.
    pub nodes: u64,
    /// Nodes skipped because no group's frustum meets them (or they end before `tmin`):
    /// view-frustum culling of whole subtrees.
    pub outside: u64,
    /// Nodes skipped because they start beyond the farthest current hit of every group
    /// whose frustum may meet them: occlusion culling.
    pub occluded: u64,
    /// Leaves whose triangles were tested.
    pub leaves: u64,
    /// Triangles checked against a grid's rays by their projected rectangles.
    pub rect_tests: u64,
    /// Full ray-triangle tests (for rays that are no grid: the triangles of the leaves each
    /// ray reached, before any rectangle test).
    pub triangle_tests: u64,
}

impl TraversalStats {
    /// Counts a node no group needs: occluded when some group had it beyond its hits,
    /// outside otherwise.
    #[inline]
    fn skipped(&mut self, occluded: bool) {
        if occluded {
            self.occluded += 1;
        } else {
            self.outside += 1;
        }
    }
}

impl std::ops::AddAssign for TraversalStats {
    fn add_assign(&mut self, o: Self) {
        self.nodes += o.nodes;
        self.outside += o.outside;
        self.occluded += o.occluded;
        self.leaves += o.leaves;
        self.rect_tests += o.rect_tests;
        self.triangle_tests += o.triangle_tests;
    }
}

/// A group of rays of a bundle ([`Bvh::closest_hits_ordered`]): their frustum, their range
/// in the bundle's ray list, and, when they are pixel rays laid out row-major, the number of
/// columns (0 otherwise).
#[derive(Debug, Clone)]
pub struct RayGroup {
    /// A frustum holding every ray of the group.
    pub frustum: Frustum,
    /// The group's rays in the bundle's list.
    pub rays: std::ops::Range<usize>,
    /// Columns of the row-major layout (0: no layout known).
    pub cols: usize,
}

/// The keys of a grid of at most 4 x 4 primary rays (row-major), one per column and row.
#[derive(Debug, Clone, Copy)]
struct RayGrid {
    cols: usize,
    rows: usize,
    xs: [f64; 4],
    ys: [f64; 4],
}

impl RayGrid {
    /// The rectangle of the grid's keys, `[x0, y0, x1, y1]`.
    fn rect(&self) -> [f64; 4] {
        let xs = &self.xs[..self.cols];
        let ys = &self.ys[..self.rows];
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        [min(xs), min(ys), max(xs), max(ys)]
    }

    /// The grid of `rays` laid out in `cols` columns, when every ray has a key and the keys
    /// of each column share x and of each row share y (None otherwise).
    fn of<T>(rays: &[T], cols: usize, key: impl Fn(&T) -> Option<[f64; 2]>) -> Option<Self> {
        if cols == 0 || cols > 4 || rays.is_empty() || !rays.len().is_multiple_of(cols) {
            return None;
        }
        let rows = rays.len() / cols;
        if rows > 4 {
            return None;
        }
        let mut g = Self {
            cols,
            rows,
            xs: [0.0; 4],
            ys: [0.0; 4],
        };
        for (i, r) in rays.iter().enumerate() {
            let [x, y] = key(r)?;
            let (row, c) = (i / cols, i % cols);
            if row == 0 {
                g.xs[c] = x;
            }
            if c == 0 {
                g.ys[row] = y;
            }
            if x != g.xs[c] || y != g.ys[row] {
                return None;
            }
        }
        Some(g)
    }
}

/// A ray prepared for the watertight test, as the bundle routines keep it.
trait PreparedRay {
    fn ray(&self) -> &WatertightRay;
}

impl<A, B> PreparedRay for (WatertightRay, A, B) {
    #[inline]
    fn ray(&self) -> &WatertightRay {
        &self.0
    }
}

impl<A> PreparedRay for (WatertightRay, A) {
    #[inline]
    fn ray(&self) -> &WatertightRay {
        &self.0
    }
}

/// Conservative bounds, per BVH slot, of each triangle's projection as primary rays see it:
/// for perspective rays from the eye (the view-space origin), the rectangle of `x / -z`,
/// `y / -z` over its vertices; for orthographic rays along -z, the rectangle of `x, y`. A
/// primary ray can hit a triangle only if its key (the direction's `x / -z, y / -z`, or the
/// origin's `x, y`) lies in the rectangle, so testing it first rejects most triangles of a
/// leaf with four comparisons (the screen-space enclosures of Roth 1982). Rectangles are
/// widened by 1e-7 of their coordinates' magnitude (the triangle test's rounding is a few
/// units of 1e-16 of it) and rounded outward to f32; triangles reaching the eye plane (or
/// beyond f32) get the whole plane, so the filter never rejects a triangle the watertight
/// test would hit and no result changes.
#[derive(Debug, Clone)]
pub struct PrimaryBounds {
    /// The [`Bvh`] whose slots and nodes these index (bounds of another tree are ignored).
    bvh: u64,
    perspective: bool,
    rects: Vec<[f32; 4]>,
    /// The same for each node's box (indexed like the BVH's nodes).
    nodes: Vec<[f32; 4]>,
    /// For perspective rays from the eye: each node's rectangle, depth range and children in
    /// 32 bytes, siblings sharing one 64-byte line (None when the tree's layout does not
    /// pair them).
    pairs: Option<Vec<NodePair>>,
}

/// A node as perspective primary rays traverse it: its projected rectangle, its depths
/// widened by the triangle test's slack for rays from the eye and rounded outward to f32,
/// and its children (or primitives).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
struct PrimaryNode {
    rect: [f32; 4],
    near: f32,
    far: f32,
    first: u32,
    count: u32,
}

/// Two sibling nodes in one cache line (node `i` of the BVH is slot `(i + 1) % 2` of pair
/// `(i + 1) / 2`: the root alone in pair 0, siblings `2k - 1, 2k` together).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct NodePair([PrimaryNode; 2]);

impl PrimaryBounds {
    #[inline]
    fn pair_node(pairs: &[NodePair], i: u32) -> &PrimaryNode {
        let k = i as usize + 1;
        &pairs[k / 2].0[k % 2]
    }
}

impl PrimaryBounds {
    const ALL: [f32; 4] = [
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::INFINITY,
    ];

    fn rect(v: &[DVec3], perspective: bool) -> [f32; 4] {
        if perspective && !v.iter().all(|q| q.z < 0.0) {
            return Self::ALL;
        }
        let proj = |q: &DVec3| {
            if perspective {
                [q.x / -q.z, q.y / -q.z]
            } else {
                [q.x, q.y]
            }
        };
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in v {
            let p = proj(q);
            for a in 0..2 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let m = 1e-7 * lo.iter().chain(&hi).fold(0.0f64, |m, c| m.max(c.abs()));
        let r = [lo[0] - m, lo[1] - m, hi[0] + m, hi[1] + m];
        if !r
            .iter()
            .all(|c| c.is_finite() && c.abs() < f64::from(f32::MAX))
        {
            return Self::ALL;
        }
        [f32_down(r[0]), f32_down(r[1]), f32_up(r[2]), f32_up(r[3])]
    }

    /// The key of ray `(origin, dir)`, when it is a primary ray of this kind (from the exact
    /// origin with `dir.z < 0`, or along exactly -z); None otherwise (no filtering).
    #[must_use]
    #[inline]
    pub fn key(&self, origin: DVec3, dir: DVec3) -> Option<[f64; 2]> {
        if self.perspective {
            (origin == DVec3::ZERO && dir.z < 0.0).then(|| [dir.x / -dir.z, dir.y / -dir.z])
        } else {
            (dir.x == 0.0 && dir.y == 0.0 && dir.z < 0.0).then_some([origin.x, origin.y])
        }
    }
}

/// A BVH leaf reached by a tile: its nearest depth and box (widened by the slack of
/// [`depth_pad`]) and its primitive slots.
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

/// The region of space that the rays of one image tile sweep: four planes `n . p + c >= 0`,
/// and how far the rays' origins are from the coordinate origin (for the rounding slack of
/// depth culls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    planes: [(DVec3, f64); 4],
    origin_extent: f64,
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
        let origin_extent = corners
            .iter()
            .map(|(o, _)| o.abs().max_element())
            .fold(0.0, f64::max);
        Self {
            planes,
            origin_extent,
        }
    }

    /// The frustum with its apex at `apex` that holds every segment from `apex` to one of
    /// `points` (shadow rays toward a point light, from several surface points): four planes
    /// through the apex around the points' directions, widened against rounding by 1e-6 of
    /// their spread, 1e-9 radians and 1e-12 of the coordinates' size over the nearest
    /// point's distance. None when the points do not all lie strictly on one
    /// side of a plane through the apex (no such frustum), or there are none.
    #[must_use]
    pub fn toward_point(apex: DVec3, points: &[DVec3]) -> Option<Self> {
        let sum: DVec3 = points.iter().map(|&p| (p - apex).normalize_or_zero()).sum();
        let c = sum.normalize_or_zero();
        if c == DVec3::ZERO || !c.is_finite() {
            return None;
        }
        let (u, v) = c.any_orthonormal_pair();
        let (mut lo, mut hi) = (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY);
        let mut nearest = f64::INFINITY;
        let mut extent = apex.abs().max_element();
        for &p in points {
            let e = p - apex;
            let z = e.dot(c);
            if z.is_nan() || z <= 0.0 {
                return None;
            }
            let q = glam::DVec2::new(e.dot(u), e.dot(v)) / z;
            lo = lo.min(q);
            hi = hi.max(q);
            nearest = nearest.min(z);
            extent = extent.max(p.abs().max_element());
        }
        // Widened against rounding: relative to the spread, absolutely, and by the rounding
        // of coordinates far from the origin seen at the nearest point's distance.
        let m = (hi - lo).max_element() * 1e-6 + 1e-9 + extent / nearest * 1e-12;
        let (lo, hi) = (lo - m, hi + m);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let d = |a: f64, b: f64| c + u * a + v * b;
        let mut f = Self::from_corner_rays([
            (apex, d(lo.x, lo.y)),
            (apex, d(hi.x, lo.y)),
            (apex, d(hi.x, hi.y)),
            (apex, d(lo.x, hi.y)),
        ]);
        f.origin_extent = points
            .iter()
            .map(|p| p.abs().max_element())
            .fold(apex.abs().max_element(), f64::max);
        Some(f)
    }

    /// The prism along direction `dir` that holds every line through one of `points` in
    /// that direction (shadow rays toward a directional light): four planes parallel to
    /// `dir` around the points, widened by 1e-6 of their spread and 1e-12 of their size.
    /// None for a zero direction or no points.
    #[must_use]
    pub fn along(dir: DVec3, points: &[DVec3]) -> Option<Self> {
        let l = dir.normalize_or_zero();
        if l == DVec3::ZERO || points.is_empty() || !l.is_finite() {
            return None;
        }
        let (u, v) = l.any_orthonormal_pair();
        let (mut lo, mut hi) = (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY);
        let mut extent = 0.0f64;
        for &p in points {
            let q = glam::DVec2::new(p.dot(u), p.dot(v));
            lo = lo.min(q);
            hi = hi.max(q);
            extent = extent.max(p.abs().max_element());
        }
        let m = (hi - lo).max_element() * 1e-6 + extent * 1e-12;
        let (lo, hi) = (lo - m, hi + m);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let o = |a: f64, b: f64| u * a + v * b;
        let mut f = Self::from_corner_rays([
            (o(lo.x, lo.y), l),
            (o(hi.x, lo.y), l),
            (o(hi.x, hi.y), l),
            (o(lo.x, hi.y), l),
        ]);
        f.origin_extent = extent;
        Some(f)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every hit of the watertight test on a primary ray lies in the triangle's projected
    /// rectangle, for rays aimed exactly at vertices and along edges (where rounding is
    /// worst), at scales from 1e-6 to 1e6, perspective and orthographic.
    #[test]
    fn primary_rectangles_hold_every_hit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut hits = 0;
        for round in 0..400 {
            let scale = 10f64.powi(rng.random_range(-6..=6));
            let v: [DVec3; 3] = std::array::from_fn(|_| {
                DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-3.0..-0.5),
                ) * scale
            });
            let perspective = round % 2 == 0;
            let rect = PrimaryBounds::rect(&v, perspective);
            let bounds = PrimaryBounds {
                bvh: 0,
                perspective,
                rects: vec![rect],
                nodes: Vec::new(),
                pairs: None,
            };
            for k in 0..60 {
                // Aim at a vertex, a point on an edge, or inside.
                let (a, b) = (v[k % 3], v[(k + 1) % 3]);
                let f = [0.0, 1.0, 0.5, 1e-12, 1.0 - 1e-12][k % 5];
                let target = a + (b - a) * f;
                let (o, d) = if perspective {
                    (DVec3::ZERO, target / -target.z)
                } else {
                    (DVec3::new(target.x, target.y, 0.0), DVec3::NEG_Z)
                };
                let wr = WatertightRay::new(o, d);
                if wr.intersect(v[0], v[1], v[2], 0.0, f64::INFINITY).is_some() {
                    hits += 1;
                    let [x, y] = bounds.key(o, d).expect("a primary ray");
                    assert!(
                        x >= f64::from(rect[0])
                            && x <= f64::from(rect[2])
                            && y >= f64::from(rect[1])
                            && y <= f64::from(rect[3]),
                        "hit outside {rect:?}: key ({x}, {y}), triangle {v:?}"
                    );
                }
            }
        }
        assert!(hits > 5000, "the rays hit: {hits}");
    }

    /// Triangles reaching the eye plane get the whole plane; others a finite rectangle.
    #[test]
    fn triangles_at_the_eye_plane_are_never_filtered() {
        let v = [
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, -1.0),
        ];
        assert_eq!(PrimaryBounds::rect(&v, true), PrimaryBounds::ALL);
        let r = PrimaryBounds::rect(&v, false);
        assert!(r.iter().all(|c| c.is_finite()));
    }

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn soup(rng: &mut ChaCha8Rng, n: usize, scale: f64, centre: DVec3) -> TriangleSet {
        let mut set = TriangleSet::default();
        for i in 0..n {
            let c = centre + DVec3::new(rng.random(), rng.random(), rng.random()) * scale;
            let e = scale * 0.2;
            set.vertices.push(std::array::from_fn(|_| {
                c + DVec3::new(
                    rng.random_range(-e..e),
                    rng.random_range(-e..e),
                    rng.random_range(-e..e),
                )
            }));
            set.faces.push(i as u32 / 2);
        }
        set
    }

    /// Bundles of shadow rays (toward a point, and along a direction) culled by one frustum
    /// give exactly the answers of single-ray traversal, at every scale.
    #[test]
    fn shadow_bundles_give_the_single_ray_answers() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for (scale, centre) in [
            (1.0, DVec3::ZERO),
            (1e-3, DVec3::splat(1e4)),
            (1e5, DVec3::new(-3e6, 2e5, 0.0)),
        ] {
            let set = soup(&mut rng, 400, scale, centre);
            let bvh = Bvh::build(&set, BuildPreset::Fast);
            let mut differ = 0;
            let mut blocked = 0;
            for _ in 0..40 {
                // A cluster of origins on triangles, as a 4x4 block of hits would be.
                let t0 = rng.random_range(0..set.len());
                let (points, normals): (Vec<DVec3>, Vec<DVec3>) = (0..16)
                    .map(|_| {
                        let t = set.vertices[(t0 + rng.random_range(0..8)) % set.len()];
                        let (a, b) = (rng.random::<f64>() * 0.5, rng.random::<f64>() * 0.5);
                        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                        (t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b, n)
                    })
                    .unzip();
                let toward = |n: DVec3, d: DVec3| if n.dot(d) >= 0.0 { n } else { -n };
                let light = centre
                    + DVec3::new(
                        rng.random_range(-2.0..3.0),
                        rng.random_range(-2.0..3.0),
                        rng.random_range(-2.0..3.0),
                    ) * scale;
                let dir = DVec3::new(
                    rng.random_range(-1.0..1.0),
                    1.0,
                    rng.random_range(-1.0..1.0),
                );
                let mut list = LeafList::new();
                if let Some(f) = Frustum::toward_point(light, &points) {
                    bvh.leaves_in(&f, f64::NEG_INFINITY, f64::INFINITY, &mut list);
                    for (&p, &n) in points.iter().zip(&normals) {
                        let a = bvh.occluded(p, light - p, 1e-9, 1.0, None);
                        blocked += usize::from(a);
                        differ +=
                            usize::from(a != bvh.occluded_in(&list, p, light - p, 1e-9, 1.0, None));
                        let m = toward(n, light - p);
                        differ += usize::from(
                            a != bvh.occluded_in_front(
                                &list,
                                p,
                                light - p,
                                1e-9,
                                1.0,
                                None,
                                Some(m),
                            ),
                        );
                    }
                }
                let f = Frustum::along(dir, &points).expect("a direction");
                bvh.leaves_in(&f, f64::NEG_INFINITY, f64::INFINITY, &mut list);
                for (&p, &n) in points.iter().zip(&normals) {
                    let a = bvh.occluded(p, dir, 1e-9 * scale, f64::INFINITY, None);
                    blocked += usize::from(a);
                    differ += usize::from(
                        a != bvh.occluded_in(&list, p, dir, 1e-9 * scale, f64::INFINITY, None),
                    );
                    let m = toward(n, dir);
                    let b = bvh.occluded_in_front(
                        &list,
                        p,
                        dir,
                        1e-9 * scale,
                        f64::INFINITY,
                        None,
                        Some(m),
                    );
                    differ += usize::from(a != b);
                }
            }
            assert_eq!(differ, 0, "scale {scale}");
            assert!(blocked > 50, "the test must see occluded rays: {blocked}");
        }
    }

    /// Rays from far-away origins (up to 1e8 times the scene size), aimed at points on the
    /// triangles and at random points: the BVH finds exactly the hit brute force finds.
    #[test]
    fn bvh_equals_brute_force_from_far_origins() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for (scale, centre) in [
            (1.0, DVec3::ZERO),
            (1e-3, DVec3::splat(1e4)),
            (1e5, DVec3::new(-3e6, 2e5, 0.0)),
        ] {
            let set = soup(&mut rng, 300, scale, centre);
            for preset in [BuildPreset::Fastest, BuildPreset::Fast] {
                let bvh = Bvh::build(&set, preset);
                for k in 0..600 {
                    let far = 10f64.powf(rng.random_range(0.0..8.0)) * scale;
                    let dir0 = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                    .normalize();
                    let target = if k % 2 == 0 {
                        let t = set.vertices[rng.random_range(0..set.len())];
                        let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
                        let (a, b) = if a + b > 1.0 {
                            (1.0 - a, 1.0 - b)
                        } else {
                            (a, b)
                        };
                        t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b
                    } else {
                        centre + DVec3::new(rng.random(), rng.random(), rng.random()) * scale
                    };
                    let origin = target - dir0 * far;
                    let dir = target - origin;
                    let want = set.closest_hit_brute(origin, dir, 0.0, f64::INFINITY);
                    let got = bvh.closest_hit(origin, dir, 0.0, f64::INFINITY);
                    assert_eq!(got, want, "scale {scale} far {far:e} ray {k}");
                    assert_eq!(
                        bvh.occluded(origin, dir, 0.0, f64::INFINITY, None),
                        want.is_some()
                    );
                    if let Some(h) = want {
                        // Excluding the face hit finds the next face, as brute force does.
                        let next = bvh.closest_hit_excluding(
                            origin,
                            dir,
                            0.0,
                            f64::INFINITY,
                            Some(h.face),
                        );
                        let brute_next = brute(
                            set.vertices
                                .iter()
                                .zip(&set.faces)
                                .enumerate()
                                .filter(|(_, (_, f))| **f != h.face)
                                .map(|(i, (v, &f))| (*v, f, i as u32)),
                            origin,
                            dir,
                            0.0,
                            f64::INFINITY,
                        );
                        assert_eq!(next, brute_next);
                        let s = bvh.surface(&h);
                        let err = (s.point - (origin + dir * h.t)).length();
                        assert!(
                            err <= 1e-9 * (far + scale + centre.length()),
                            "{err} {:?} {h:?}",
                            s
                        );
                    }
                }
            }
        }
    }

    /// Coordinates near the f32 limit: the boxes are scaled into range, and the BVH still
    /// finds what brute force finds.
    #[test]
    fn coordinates_near_the_f32_limit() {
        let big = 3e38;
        let set = TriangleSet {
            vertices: vec![
                [
                    DVec3::ZERO,
                    DVec3::new(big, 0.0, 0.0),
                    DVec3::new(0.0, big, 0.0),
                ],
                [
                    DVec3::new(-1.0, -1.0, -5.0),
                    DVec3::new(1.0, -1.0, -5.0),
                    DVec3::new(0.0, 1.0, -5.0),
                ],
                [
                    DVec3::new(0.0, 0.0, -1.0),
                    DVec3::new(1e-38, 0.0, -1.0),
                    DVec3::new(0.0, 1e-38, -1.0),
                ],
            ],
            faces: vec![0, 1, 2],
        };
        let bvh = Bvh::build(&set, BuildPreset::Fast);
        for (o, d) in [
            (DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z),
            (DVec3::new(1e37, 1e37, 10.0), DVec3::NEG_Z),
            (DVec3::new(0.25, 0.1, 10.0), DVec3::new(0.0, 0.0, -1.0)),
            (DVec3::new(1e-39, 1e-39, 10.0), DVec3::NEG_Z),
        ] {
            let want = set.closest_hit_brute(o, d, 0.0, f64::INFINITY);
            assert!(want.is_some());
            assert_eq!(bvh.closest_hit(o, d, 0.0, f64::INFINITY), want);
        }
    }
}
