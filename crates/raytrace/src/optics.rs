//! Mirror reflection, Snell's law and the exact unpolarised Fresnel reflectance of a
//! dielectric interface (Born and Wolf 1959; the form used by Whitted 1980's successors,
//! e.g. pbrt's `FrDielectric`). O(1) each. Degenerate input: a grazing ray (`cos_i` = 0)
//! reflects completely; total internal reflection is reported, never a NaN direction.

use glam::DVec3;

/// The mirror direction of `d` about unit `n`: `d - 2 (d . n) n` (any side).
#[must_use]
#[inline]
pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - n * (2.0 * d.dot(n))
}

/// The refracted direction of unit `d` through a surface with unit normal `n` on the side
/// `d` comes from (`d . n <= 0`), with `eta` = the index of the side it comes from over the
/// index of the side it goes into (Snell's law, `eta sin_i = sin_t`); None on total internal
/// reflection.
#[must_use]
#[inline]
pub fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(d * eta + n * (eta * cos_i - cos_t))
}

/// The fraction of unpolarised light reflected at a dielectric interface, for a ray at
/// `cos_i` (cosine to the normal on its own side, 0 to 1) going from index `eta_i` into
/// `eta_t`: the mean of the squared s and p amplitude coefficients; 1 on total internal
/// reflection.
#[must_use]
pub fn fresnel_dielectric(cos_i: f64, eta_i: f64, eta_t: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    let f = 0.5 * (rs * rs + rp * rp);
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snell_holds_and_the_refracted_ray_is_unit() {
        let n = DVec3::Z;
        for deg in [0.0f64, 10.0, 30.0, 41.0, 60.0, 89.0] {
            let a = deg.to_radians();
            let d = DVec3::new(a.sin(), 0.0, -a.cos());
            let t = refract(d, n, 1.0 / 1.5).expect("into glass never reflects totally");
            assert!((t.length() - 1.0).abs() < 1e-12);
            let sin_t = t.x;
            assert!((a.sin() - 1.5 * sin_t).abs() < 1e-12, "{deg}");
        }
    }

    #[test]
    fn total_internal_reflection_past_the_critical_angle() {
        let critical = (1.0f64 / 1.5).asin();
        let n = DVec3::Z;
        let at = |a: f64| DVec3::new(a.sin(), 0.0, -a.cos());
        assert!(refract(at(critical - 1e-6), n, 1.5).is_some());
        assert!(refract(at(critical + 1e-6), n, 1.5).is_none());
        assert_eq!(fresnel_dielectric((critical + 1e-6).cos(), 1.5, 1.0), 1.0);
    }

    #[test]
    fn fresnel_at_normal_incidence_and_at_grazing() {
        // ((n1 - n2) / (n1 + n2))^2 = 0.04 for glass.
        assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-12);
        assert!((fresnel_dielectric(1.0, 1.5, 1.0) - 0.04).abs() < 1e-12);
        assert!((fresnel_dielectric(0.0, 1.0, 1.5) - 1.0).abs() < 1e-12);
        // Brewster's angle: the p component vanishes, F = rs^2 / 2.
        let b = 1.5f64.atan();
        let f = fresnel_dielectric(b.cos(), 1.0, 1.5);
        let t = (b.sin() / 1.5).asin();
        let rs = (b.cos() - 1.5 * t.cos()) / (b.cos() + 1.5 * t.cos());
        assert!((f - rs * rs / 2.0).abs() < 1e-12);
        // Same interface, both directions, at angles that correspond: equal reflectance.
        let a = 0.5f64;
        let t = (a.sin() / 1.5).asin();
        assert!(
            (fresnel_dielectric(a.cos(), 1.0, 1.5) - fresnel_dielectric(t.cos(), 1.5, 1.0)).abs()
                < 1e-12
        );
    }

    #[test]
    fn reflection_keeps_the_angle() {
        let d = DVec3::new(0.6, 0.0, -0.8);
        let r = reflect(d, DVec3::Z);
        assert_eq!(r, DVec3::new(0.6, 0.0, 0.8));
    }
}
