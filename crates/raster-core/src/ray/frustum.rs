//! Frusta of ray bundles: the region of space that the rays of one image tile sweep (four
//! planes), or a bundle of shadow rays toward a point or along a direction, and the
//! conservative box test that bundle traversals use (after Reshetov, Soupikov and Hurley
//! 2005). O(1) per box. Degenerate input: a bundle whose planes cannot be formed gives no
//! frustum (None), and callers then trace rays one by one.

use glam::DVec3;

/// The region of space that the rays of one image tile sweep: four planes `n . p + c >= 0`,
/// and how far the rays' origins are from the coordinate origin (for the rounding slack of
/// depth culls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    pub(super) planes: [(DVec3, f64); 4],
    pub(super) origin_extent: f64,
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
