//! Bundles of coherent rays traversed together near to far with occlusion (groups of rays
//! in their frusta, 4 x 4 grids of primary rays tested through [`PrimaryBounds`]), and the
//! counters of what a bundle traversal skipped ([`TraversalStats`]).
//!
//! The same hits as [`Bvh::closest_hit`] per ray, by the same tie rule, whatever the
//! grouping. O(log n) expected per ray, with the node and leaf work shared by the rays of a
//! group.

use glam::DVec3;

use crate::ray::bvh::Bvh;
use crate::ray::frustum::Frustum;
use crate::ray::leaves::LeafList;
use crate::ray::primary::{NodePair, PrimaryBounds};
use crate::ray::slab::{depth_pad, slab};
use crate::ray::triangles::Hit;
use crate::ray::watertight::WatertightRay;

counters! {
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
}

impl TraversalStats {
    /// Counts a node no group needs: occluded when some group had it beyond its hits,
    /// outside otherwise.
    #[inline]
    pub(super) fn skipped(&mut self, occluded: bool) {
        if occluded {
            self.occluded += 1;
        } else {
            self.outside += 1;
        }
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
pub(super) struct RayGrid {
    pub(super) cols: usize,
    pub(super) rows: usize,
    pub(super) xs: [f64; 4],
    pub(super) ys: [f64; 4],
}

impl RayGrid {
    /// The rectangle of the grid's keys, `[x0, y0, x1, y1]`.
    pub(super) fn rect(&self) -> [f64; 4] {
        let xs = &self.xs[..self.cols];
        let ys = &self.ys[..self.rows];
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        [min(xs), min(ys), max(xs), max(ys)]
    }

    /// The grid of `rays` laid out in `cols` columns, when every ray has a key and the keys
    /// of each column share x and of each row share y (None otherwise).
    pub(super) fn of<T>(
        rays: &[T],
        cols: usize,
        key: impl Fn(&T) -> Option<[f64; 2]>,
    ) -> Option<Self> {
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
pub(super) trait PreparedRay {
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

/// The groups of `parent_mask` that a node starting at depth `near` serves in a bundle
/// traversal: those whose farthest hit so far (`bound`) it does not start beyond and that
/// `meets` it; and whether some group dropped it for depth alone (occlusion).
#[inline]
pub(super) fn group_mask(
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
pub(super) fn rects_overlap(k: [f64; 4], r: [f32; 4]) -> bool {
    k[2] >= f64::from(r[0])
        && k[0] <= f64::from(r[2])
        && k[3] >= f64::from(r[1])
        && k[1] <= f64::from(r[3])
}

/// Pushes two children of a bundle traversal so that the nearer (by the depth given with
/// each) is popped first; ties keep `a` first.
#[inline]
pub(super) fn push_nearer_last<T: PartialOrd>(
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

impl Bvh {
    /// [`Bvh::closest_hits_ordered`] for perspective pixel rays from the eye, every group a
    /// grid: the traversal reads only the paired node records of [`PrimaryBounds`] (the
    /// projected rectangle against each group's keys, the depth range against the hits so
    /// far), 32 bytes a node with siblings in one cache line, never the BVH's own nodes. The
    /// same decisions as the general loop, each at least as conservative (f32 depths rounded
    /// outward), so the same hits.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn primary_hits_ordered(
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

    /// Tests the triangles in BVH slots `slots` against a grid of primary rays: each
    /// triangle's projected rectangle selects the grid's columns and rows it can reach (eight
    /// comparisons for up to 16 rays), and only those rays run the full test. Rays whose
    /// current hit is nearer than `near` (the leaf's nearest depth) are left out. The same
    /// hits as testing every ray against every triangle.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(super) fn test_leaf_grid<P: PreparedRay>(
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
}
