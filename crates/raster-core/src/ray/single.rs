//! Single rays through the BVH: nearer child first, from any origin (closest hit, closest
//! hit leaving a face out, occlusion, every hit along a segment).
//!
//! O(log n) expected per query. Ties: the closest hit by [`Hit`]'s order, the same hit as
//! [`TriangleSet::closest_hit_brute`](crate::ray::TriangleSet::closest_hit_brute).

use glam::DVec3;

use crate::numeric::gamma;
use crate::ray::bvh::Bvh;
use crate::ray::slab::slab_entry;
use crate::ray::triangles::Hit;
use crate::ray::watertight::WatertightRay;

/// A fixed stack of node indices that spills to the heap when a tree is deeper than usual.
pub(super) struct NodeStack {
    pub(super) fixed: [(u32, f64); 64],
    pub(super) len: usize,
    pub(super) spill: Vec<(u32, f64)>,
}

impl NodeStack {
    #[inline]
    pub(super) fn new() -> Self {
        Self {
            fixed: [(0, 0.0); 64],
            len: 0,
            spill: Vec::new(),
        }
    }
    #[inline]
    pub(super) fn push(&mut self, n: u32, t: f64) {
        if self.len < self.fixed.len() {
            self.fixed[self.len] = (n, t);
            self.len += 1;
        } else {
            self.spill.push((n, t));
        }
    }
    #[inline]
    pub(super) fn pop(&mut self) -> Option<(u32, f64)> {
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

impl Bvh {
    /// Single-ray traversal, nearer child first: calls `leaf(slots, &mut tmax)` for every
    /// leaf whose box the ray meets within `[tmin, tmax]` (tmax as the callback last set
    /// it); stops when the callback returns true.
    #[inline]
    pub(super) fn traverse(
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
    /// a ray leaves, where offsetting its origin ([`SurfacePoint::spawn_origin`](crate::ray::SurfacePoint::spawn_origin)) is not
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

    /// The light that passes along a shadow ray: the product of `transmit(face)` over every
    /// face hit with `t` in `[tmin, tmax]`, each face once (a ray through a face's own
    /// diagonal meets both its triangles), in increasing face id order; 1 where nothing is
    /// hit. The per-surface attenuation of ray tracing's transmissive shadows and the
    /// reference of [`LightOBuffer::transmittance`](crate::ray::LightOBuffer::transmittance),
    /// which multiplies in the same order.
    #[must_use]
    pub fn transmittance(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
        transmit: impl Fn(u32) -> f32,
    ) -> f32 {
        let mut faces: Vec<u32> = Vec::new();
        self.all_hits(origin, dir, tmin, tmax, |h| faces.push(h.face));
        faces.sort_unstable();
        faces.dedup();
        faces.iter().map(|&f| transmit(f)).product()
    }
}
