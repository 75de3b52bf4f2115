//! Watertight ray–triangle intersection (Woop, Benthin and Wald 2013), in f64, double-sided.
//!
//! The ray is permuted so that its dominant axis is z and sheared to +z; each edge function
//! is then a 2D determinant of sheared vertices. Two triangles sharing an edge compute that
//! edge's function from the same operands, so the values are exact negations and a ray
//! through the edge hits one of them, never neither. When an edge function rounds to exactly
//! zero it is recomputed with Shewchuk's exact `orient2d` (robust crate), so its sign is that
//! of the exact determinant of the sheared points. O(1) per test. Degenerate input: a
//! triangle whose determinant is 0 (zero area as seen along the ray) is never hit.

use glam::DVec3;

use crate::geom::predicates::orient2d;
use crate::numeric::gamma;

/// A ray with its shear precomputed, for many triangle tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatertightRay {
    /// Origin.
    pub origin: DVec3,
    /// Direction (not necessarily unit).
    pub dir: DVec3,
    pub(super) k: [usize; 3],
    pub(super) shear: DVec3,
}

/// A hit on a triangle: parameter and barycentrics, `p = (1 - u - v) v0 + u v1 + v v2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f64,
    /// Barycentric weight of vertex 1.
    pub u: f64,
    /// Barycentric weight of vertex 2.
    pub v: f64,
}

impl WatertightRay {
    /// Precomputes the permutation and shear of a ray. `dir` must not be zero.
    #[must_use]
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let shear = DVec3::new(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
        Self {
            origin,
            dir,
            k: [kx, ky, kz],
            shear,
        }
    }

    /// Intersects triangle `(v0, v1, v2)` for `t` in `[tmin, tmax]` (both ends included).
    #[must_use]
    #[inline]
    pub fn intersect(
        &self,
        v0: DVec3,
        v1: DVec3,
        v2: DVec3,
        tmin: f64,
        tmax: f64,
    ) -> Option<TriangleHit> {
        let [kx, ky, kz] = self.k;
        let s = self.shear;
        // Translate to the ray origin, then shear and permute.
        let a = v0 - self.origin;
        let b = v1 - self.origin;
        let c = v2 - self.origin;
        let (ax, ay) = (a[kx] - s.x * a[kz], a[ky] - s.y * a[kz]);
        let (bx, by) = (b[kx] - s.x * b[kz], b[ky] - s.y * b[kz]);
        let (cx, cy) = (c[kx] - s.x * c[kz], c[ky] - s.y * c[kz]);
        // Edge functions; exact sign when they round to zero.
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 {
            u = orient0(cx, cy, bx, by);
        }
        if v == 0.0 {
            v = orient0(ax, ay, cx, cy);
        }
        if w == 0.0 {
            w = orient0(bx, by, ax, ay);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        // Hit distance, scaled by det.
        let (az, bz, cz) = (s.z * a[kz], s.z * b[kz], s.z * c[kz]);
        let t_scaled = u * az + v * bz + w * cz;
        let t = t_scaled / det;
        if !(t >= tmin && t <= tmax) {
            return None;
        }
        Some(TriangleHit {
            t,
            u: v / det,
            v: w / det,
        })
    }
}

impl TriangleHit {
    /// The hit point recomputed from the barycentrics on triangle `v`, with its error bound
    /// and the triangle's geometric normal (unit, by the winding `v0 v1 v2`).
    #[must_use]
    pub fn surface(&self, v: [DVec3; 3]) -> SurfacePoint {
        let b = [1.0 - self.u - self.v, self.u, self.v];
        let terms = [v[0] * b[0], v[1] * b[1], v[2] * b[2]];
        let point = terms[0] + terms[1] + terms[2];
        let abs_sum = terms[0].abs() + terms[1].abs() + terms[2].abs();
        // b0 = 1 - u - v carries an absolute error of a few ulps of 1 (pbrt computes it from
        // its own edge function, with a relative error): add that, times |v0|.
        let b0_error = v[0].abs() * (3.0 * f64::EPSILON);
        SurfacePoint {
            point,
            error: abs_sum * gamma(7) + b0_error,
            normal: (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero(),
        }
    }
}

/// A point on a surface found by a ray, ready to spawn further rays from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The point (from the barycentrics).
    pub point: DVec3,
    /// Per axis, a bound on how far the computed point is from the exact one.
    pub error: DVec3,
    /// Unit geometric normal of the triangle (its winding's side).
    pub normal: DVec3,
}

impl SurfacePoint {
    /// An origin for a ray leaving the surface in direction `dir`: the point moved along
    /// the normal, to the side `dir` goes, by the extent of its error box in that direction,
    /// then rounded one ulp further away (pbrt-v4's `OffsetRayOrigin`). A ray from it
    /// cannot hit the surface it leaves.
    #[must_use]
    pub fn spawn_origin(&self, dir: DVec3) -> DVec3 {
        let n = self.normal;
        let d = n.abs().dot(self.error);
        let mut offset = n * d;
        if dir.dot(n) < 0.0 {
            offset = -offset;
        }
        let mut p = self.point + offset;
        for a in 0..3 {
            if offset[a] > 0.0 {
                p[a] = p[a].next_up();
            } else if offset[a] < 0.0 {
                p[a] = p[a].next_down();
            }
        }
        p
    }
}

/// `px * qy - py * qx` with its exact sign: the exact `orient2d` of (0, 0), p, q.
pub(super) fn orient0(px: f64, py: f64, qx: f64, qy: f64) -> f64 {
    orient2d(
        glam::DVec2::ZERO,
        glam::DVec2::new(px, py),
        glam::DVec2::new(qx, qy),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_centroid_and_misses_outside() {
        let (a, b, c) = (
            DVec3::new(0.0, 0.0, -5.0),
            DVec3::new(1.0, 0.0, -5.0),
            DVec3::new(0.0, 1.0, -5.0),
        );
        let r = WatertightRay::new(DVec3::ZERO, (a + b + c) / 3.0);
        let h = r.intersect(a, b, c, 0.0, f64::INFINITY).unwrap();
        assert!((h.t - 1.0).abs() < 1e-12);
        assert!((h.u - 1.0 / 3.0).abs() < 1e-12 && (h.v - 1.0 / 3.0).abs() < 1e-12);
        // Double-sided: the reversed triangle is hit too.
        assert!(r.intersect(a, c, b, 0.0, f64::INFINITY).is_some());
        let miss = WatertightRay::new(DVec3::ZERO, DVec3::new(2.0, 2.0, -5.0));
        assert!(miss.intersect(a, b, c, 0.0, f64::INFINITY).is_none());
        // Range is respected.
        assert!(r.intersect(a, b, c, 2.0, 3.0).is_none());
    }

    #[test]
    fn shared_edge_is_hit_by_exactly_one_or_both_never_neither() {
        // Two triangles sharing the diagonal of a square; rays along the diagonal.
        let p = [
            DVec3::new(0.0, 0.0, -3.0),
            DVec3::new(1.0, 0.0, -3.3),
            DVec3::new(1.0, 1.0, -3.1),
            DVec3::new(0.0, 1.0, -2.9),
        ];
        // Interior points of the shared edge (its ends are corners of the open quad).
        for i in 1..1000 {
            let s = f64::from(i) / 1000.0;
            let target = p[0] + (p[2] - p[0]) * s;
            let r = WatertightRay::new(
                DVec3::new(0.1, 0.2, 0.0),
                target - DVec3::new(0.1, 0.2, 0.0),
            );
            let h1 = r.intersect(p[0], p[1], p[2], 0.0, f64::INFINITY);
            let h2 = r.intersect(p[0], p[2], p[3], 0.0, f64::INFINITY);
            assert!(
                h1.is_some() || h2.is_some(),
                "ray {i} passed through the edge: {r:?}"
            );
        }
    }

    #[test]
    fn spawned_rays_do_not_hit_their_own_surface() {
        // Triangles at every scale; rays leaving them at grazing and steep angles, both
        // sides, never hit them again.
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut tested = 0;
        for scale in [1e-4, 1.0, 1e5, 1e30] {
            for _ in 0..200 {
                let c = DVec3::new(rnd(), rnd(), rnd()) * 10.0 * scale;
                let v = [0, 1, 2].map(|_| c + (DVec3::new(rnd(), rnd(), rnd()) - 0.5) * scale);
                let target = v[0] * 0.2 + v[1] * 0.3 + v[2] * 0.5;
                let o = c + DVec3::new(0.3, -0.7, 2.0) * scale;
                let r = WatertightRay::new(o, target - o);
                let Some(h) = r.intersect(v[0], v[1], v[2], 0.0, f64::INFINITY) else {
                    continue;
                };
                let s = h.surface(v);
                assert!((s.point - target).length() <= s.error.length() * 4.0 + 1e-12 * scale);
                for k in 0..8 {
                    let a = f64::from(k) * 0.7;
                    let t = s.normal.any_orthonormal_vector();
                    let dir = t * a.cos()
                        + s.normal * (a.sin() * 1e-3 * if k % 2 == 0 { 1.0 } else { -1.0 });
                    let back = WatertightRay::new(s.spawn_origin(dir), dir);
                    assert!(
                        back.intersect(v[0], v[1], v[2], 0.0, f64::INFINITY)
                            .is_none(),
                        "scale {scale}: self-hit"
                    );
                    tested += 1;
                }
            }
        }
        assert!(tested > 4000);
    }
}
