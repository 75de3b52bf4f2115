//! The BVH itself: an obvhs BVH2 (built by PLOC, Meister and Bittner 2018) over f32 boxes
//! rounded outward around f64 triangles, its build presets, and the leaf tests every
//! traversal shares (the f64 watertight test of [`crate::ray::watertight`]).
//!
//! obvhs only builds the tree: its bundled triangle test and its slab test on
//! zero-thickness boxes lose rays through shared edges (../shared/DEPENDENCIES.md section
//! 4.4), so every box is rounded outward to f32, scaled by a power of two when the
//! coordinates would not fit in f32 ([`crate::ray::slab`]), and every query is our own code.
//! Build O(n log n). Ties: the leaf tests keep the better hit by [`Hit`]'s order (smallest
//! `t`, then face id, then triangle index), whatever the traversal order.

use std::sync::OnceLock;
use std::time::Duration;

use glam::DVec3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::{Boundable, BvhBuildParams};

use crate::ray::primary::PrimaryBounds;
use crate::ray::slab::{box_scale, node_box, outward_box};
use crate::ray::triangles::{Hit, TriangleSet};
use crate::ray::watertight::{SurfacePoint, WatertightRay};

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
    pub(super) fn params(self) -> BvhBuildParams {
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
pub(super) struct BoxPrim(Aabb);

impl Boundable for BoxPrim {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

/// A BVH over a [`TriangleSet`].
pub struct Bvh {
    pub(super) bvh: Bvh2,
    // Triangles in BVH slot order: vertices, face id, triangle index.
    pub(super) tris: Vec<([DVec3; 3], u32, u32)>,
    // Slot of each triangle index.
    pub(super) slot_of: Vec<u32>,
    // Node boxes hold coordinates times `scale` (a power of two); `inv_scale` undoes it.
    pub(super) inv_scale: f64,
    pub(super) build_time: Duration,
    // Projected bounds of the triangles for primary rays, built on first use.
    pub(super) primary: [OnceLock<PrimaryBounds>; 2],
    // Unique per build, so that bounds are only ever used with the tree they index.
    pub(super) id: u64,
}

/// The next [`Bvh`] id.
pub(super) static NEXT_BVH_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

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
    pub(super) fn node_box(&self, n: &obvhs::bvh2::node::Bvh2Node) -> (DVec3, DVec3) {
        node_box(n, self.inv_scale)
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
    pub(super) fn test(
        &self,
        wr: &WatertightRay,
        slot: usize,
        tmin: f64,
        tmax: f64,
    ) -> Option<Hit> {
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
    pub(super) fn test_leaf(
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

    /// [`Bvh::test_leaf`] (no exclusion) for a primary ray with its key in `key`: triangles
    /// whose projected bounds leave the key out are rejected before the full test (they
    /// cannot be hit: [`PrimaryBounds`]).
    #[inline]
    pub(super) fn test_leaf_keyed(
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

    /// The projected bounds of the triangles for primary rays ([`PrimaryBounds`]), for a
    /// BVH over view-space triangles: of perspective rays from the eye when `perspective`,
    /// of orthographic rays along -z otherwise. Built on first use (in parallel) and kept:
    /// make the first call outside rayon jobs that may need it too (as for
    /// `View::bvh`).
    pub fn primary_bounds(&self, perspective: bool) -> &PrimaryBounds {
        self.primary[usize::from(perspective)].get_or_init(|| {
            PrimaryBounds::build(
                self.id,
                perspective,
                &self.tris,
                &self.bvh.nodes,
                self.inv_scale,
            )
        })
    }
}
