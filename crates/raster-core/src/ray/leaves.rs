//! Leaf lists of image tiles: the BVH leaves a tile's frustum can reach, near to far
//! ([`Bvh::leaves_in`]), narrowed for sub-tiles ([`LeafList::filter`]), and the single
//! rays and shadow rays tested against such a list ([`Bvh::closest_hit_in`],
//! [`Bvh::occluded_in`]). The same hits as single-ray traversal, by the same tie rule.

use glam::DVec3;

use crate::ray::bvh::Bvh;
use crate::ray::frustum::Frustum;
use crate::ray::primary::PrimaryBounds;
use crate::ray::slab::{depth_pad, slab};
use crate::ray::triangles::Hit;
use crate::ray::watertight::WatertightRay;

/// A BVH leaf reached by a tile: its nearest depth and box (widened by the slack of
/// [`depth_pad`]) and its primitive slots.
#[derive(Debug, Clone, Copy)]
pub(super) struct Leaf {
    pub(super) near: f64,
    pub(super) lo: DVec3,
    pub(super) hi: DVec3,
    pub(super) first: u32,
    pub(super) count: u32,
}

/// BVH leaves in near-to-far order, as reached by a bundle of rays ([`Bvh::leaves_in`]).
#[derive(Debug, Default, Clone)]
pub struct LeafList {
    pub(super) leaves: Vec<Leaf>,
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

impl Bvh {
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
