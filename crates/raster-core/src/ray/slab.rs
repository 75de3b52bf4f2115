//! Boxes for the BVH: f32 boxes rounded outward around f64 triangles, the power-of-two scale
//! for coordinates beyond f32, and the conservative f64 slab tests (pbrt-v4's
//! `Bounds3::IntersectP` with the far distance enlarged by `1 + 2 gamma(3)`), so that no
//! ray that the watertight triangle test would find in a box is rejected, from any origin.
//! O(1) per test. Degenerate input: a zero direction component tests the origin against
//! that slab.

use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;

use crate::numeric::gamma;

/// The largest f32 not above `x` (beyond the f32 range: `f32::MAX` above, -inf below).
#[inline]
pub(super) fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The smallest f32 not below `x` (beyond the f32 range: inf above, `-f32::MAX` below).
#[inline]
pub(super) fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// The box of `v` scaled by `scale`, rounded outward to f32: it contains the scaled
/// triangle exactly.
pub(super) fn outward_box(v: &[DVec3; 3], scale: f64) -> Aabb {
    let lo = v[0].min(v[1]).min(v[2]) * scale;
    let hi = v[0].max(v[1]).max(v[2]) * scale;
    Aabb::new(
        Vec3A::new(f32_down(lo.x), f32_down(lo.y), f32_down(lo.z)),
        Vec3A::new(f32_up(hi.x), f32_up(hi.y), f32_up(hi.z)),
    )
}

/// The power of two that brings every coordinate of `tris` below a sixteenth of f32::MAX
/// (1 for ordinary scenes).
pub(super) fn box_scale(tris: &[[DVec3; 3]]) -> f64 {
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
pub(super) fn slab_entry(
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
pub(super) fn slab_entry_padded(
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

/// Does the ray meet box `[lo, hi]`, already widened ([`depth_pad`]), for some `t` in
/// `[tmin, tmax]`? ([`slab_entry_padded`].)
#[inline]
pub(super) fn slab(
    o: DVec3,
    d: DVec3,
    inv: DVec3,
    lo: DVec3,
    hi: DVec3,
    tmin: f64,
    tmax: f64,
) -> bool {
    slab_entry_padded(o, d, inv, lo, hi, tmin, tmax).is_some()
}

/// The slack of box `[lo, hi]` for rays whose origins lie within `origin_extent` of the
/// coordinate origin: the triangle test is accurate to a few ulps of the vertices'
/// coordinates relative to the ray origin (at most their magnitude plus the origin's), so a
/// box widened by this on every side holds every hit the test can report, and a depth cull
/// is made only beyond it.
#[inline]
pub(super) fn depth_pad(lo: DVec3, hi: DVec3, origin_extent: f64) -> f64 {
    gamma(8) * (lo.abs().max(hi.abs()).max_element() + origin_extent)
}

/// The box of node `n` in the triangles' own coordinates, for boxes scaled by
/// `1 / inv_scale` when built.
#[inline]
pub(super) fn node_box(n: &obvhs::bvh2::node::Bvh2Node, inv_scale: f64) -> (DVec3, DVec3) {
    let (lo, hi) = (n.aabb.min.as_dvec3(), n.aabb.max.as_dvec3());
    if inv_scale == 1.0 {
        (lo, hi)
    } else {
        (lo * inv_scale, hi * inv_scale)
    }
}
