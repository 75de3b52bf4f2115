//! Projected bounds for primary rays: per BVH slot, the rectangle of each triangle's
//! projection as perspective rays from the eye (or orthographic rays along -z) see it, the
//! same for every node, and for perspective rays the paired 32-byte node records that the
//! primary traversal reads (the screen-space enclosures of Roth 1982).
//!
//! O(n) to build, in parallel. Conservative: rectangles are widened and rounded outward to
//! f32, and triangles reaching the eye plane (or beyond f32) get the whole plane, so the
//! filter never rejects a triangle the watertight test would hit and no result changes.

use glam::DVec3;
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;

use crate::ray::slab::{depth_pad, f32_down, f32_up, node_box};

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
    pub(super) bvh: u64,
    pub(super) perspective: bool,
    pub(super) rects: Vec<[f32; 4]>,
    /// The same for each node's box (indexed like the BVH's nodes).
    pub(super) nodes: Vec<[f32; 4]>,
    /// For perspective rays from the eye: each node's rectangle, depth range and children in
    /// 32 bytes, siblings sharing one 64-byte line (None when the tree's layout does not
    /// pair them).
    pub(super) pairs: Option<Vec<NodePair>>,
}

/// A node as perspective primary rays traverse it: its projected rectangle, its depths
/// widened by the triangle test's slack for rays from the eye and rounded outward to f32,
/// and its children (or primitives).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub(super) struct PrimaryNode {
    pub(super) rect: [f32; 4],
    pub(super) near: f32,
    pub(super) far: f32,
    pub(super) first: u32,
    pub(super) count: u32,
}

/// Two sibling nodes in one cache line (node `i` of the BVH is slot `(i + 1) % 2` of pair
/// `(i + 1) / 2`: the root alone in pair 0, siblings `2k - 1, 2k` together).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
pub(super) struct NodePair(pub(super) [PrimaryNode; 2]);

impl PrimaryBounds {
    #[inline]
    pub(super) fn pair_node(pairs: &[NodePair], i: u32) -> &PrimaryNode {
        let k = i as usize + 1;
        &pairs[k / 2].0[k % 2]
    }
}

impl PrimaryBounds {
    pub(super) const ALL: [f32; 4] = [
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::INFINITY,
    ];

    pub(super) fn rect(v: &[DVec3], perspective: bool) -> [f32; 4] {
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

impl PrimaryBounds {
    /// The bounds of the triangles `tris` (in BVH slot order) and nodes `nodes` of BVH
    /// `bvh` (boxes scaled by `1 / inv_scale`).
    pub(super) fn build(
        bvh: u64,
        perspective: bool,
        tris: &[([DVec3; 3], u32, u32)],
        nodes: &[Bvh2Node],
        inv_scale: f64,
    ) -> Self {
        PrimaryBounds {
            bvh,
            perspective,
            rects: tris
                .par_iter()
                .map(|(v, _, _)| PrimaryBounds::rect(v, perspective))
                .collect(),
            // A node's box holds its triangles, so its projected corners bound theirs (the
            // projection is monotone along each axis over a box in front of the eye).
            nodes: nodes
                .par_iter()
                .map(|n| {
                    let (lo, hi) = node_box(n, inv_scale);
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
            pairs: perspective
                .then(|| primary_pairs(nodes, inv_scale))
                .flatten(),
        }
    }
}

/// The paired node records of [`PrimaryBounds`] (perspective), or None when some
/// node's children do not start at an odd index.
pub(super) fn primary_pairs(nodes: &[Bvh2Node], inv_scale: f64) -> Option<Vec<NodePair>> {
    if nodes
        .iter()
        .any(|n| n.prim_count == 0 && n.first_index % 2 == 0)
    {
        return None;
    }
    let mut pairs = vec![NodePair::default(); nodes.len().div_ceil(2) + 1];
    for (i, n) in nodes.iter().enumerate() {
        let (lo, hi) = node_box(n, inv_scale);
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
