//! The local illumination model, one function of material, point, normal, eye and lights:
//!
//! `I = I_a K_a + K_e + sum_i f_att,i I_p,i [K_d (N . L_i) + K_s (R_i . V)^n]`
//!
//! per wavelength sample, with `K_a = k_a O_a`, `K_d = k_d O_d`, `K_s = k_s O_s` and `n` the
//! MTL fields `Ka`, `Kd`, `Ks`, `Ns`, and the emission `Ke` as its own term. Ambient (Bouknight
//! 1970), Lambert diffuse, Phong's specular term (Phong 1975: `R` the mirror direction of
//! `L` about `N`) or Blinn's (Blinn 1977: `(N . H)^n`, `H` halfway between `L` and `V`),
//! attenuation `f_att = min(1, 1 / (c1 + c2 d + c3 d^2))` for point lights (1 for
//! directional ones), any number of lights. A light with `N . L <= 0` contributes nothing,
//! and no specular term on the unlit side; the caller may block a light (shadow rays). The
//! specular term is that of MTL `illum` 2 and above with a non-zero `Ks`. Everything is
//! decided once per scene ([`Needs`]): with no specular material in use, no specular term is
//! evaluated; with no lights, only ambient and emission; counters ([`TermCounts`]) say
//! which terms ran, and skipping never changes a result (each skipped term is an exact
//! zero). O(lights x samples) per evaluation. Degenerate input: a zero normal or a light at
//! the point itself gives no diffuse or specular contribution.

use glam::{DVec3, Vec3};
use raster_core::{Light, Scene};

use crate::spectrum::{SpectralBasis, Spectrum};

/// The specular term's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SpecularModel {
    /// Phong 1975: `(R . V)^n`.
    #[default]
    Phong,
    /// Blinn 1977: `(N . H)^n`.
    BlinnPhong,
}

/// Options of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModelOptions {
    /// Phong or Blinn-Phong.
    pub specular: SpecularModel,
    /// Skip what the scene does not need (never changes a result; off for testing that).
    pub skip_unneeded: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            specular: SpecularModel::Phong,
            skip_unneeded: true,
        }
    }
}

/// A material in spectral form.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralMaterial {
    /// `Ka`.
    pub ka: Spectrum,
    /// `Kd`.
    pub kd: Spectrum,
    /// `Ks` (zero when the material has no specular term: `illum` < 2).
    pub ks: Spectrum,
    /// `Ke`.
    pub ke: Spectrum,
    /// `Ns`.
    pub ns: f32,
    /// True when the specular term can be non-zero.
    pub specular: bool,
}

/// `s^n` for the specular term: by repeated squaring when `n` is a whole number up to 1024
/// (MTL exponents usually are: faster, and within about `n / 2` ulps of `powf`), `powf`
/// otherwise.
#[must_use]
#[inline]
pub fn specular_power(s: f32, n: f32) -> f32 {
    if n.fract() == 0.0 && (0.0..=1024.0).contains(&n) {
        // Exponentiation by squaring, inlined.
        let (mut base, mut e, mut r) = (s, n as u32, 1.0f32);
        while e > 0 {
            if e & 1 == 1 {
                r *= base;
            }
            base *= base;
            e >>= 1;
        }
        r
    } else {
        s.powf(n)
    }
}

/// A light in spectral form.
#[derive(Debug, Clone, PartialEq)]
pub enum SpectralLight {
    /// A point light.
    Point {
        /// World position.
        position: DVec3,
        /// `I_p`.
        intensity: Spectrum,
        /// `(c1, c2, c3)`.
        attenuation: DVec3,
        /// `f_att` when it does not depend on the distance (`c2 = c3 = 0`).
        constant: Option<f64>,
    },
    /// A directional light.
    Directional {
        /// Unit vector toward the light.
        to_light: DVec3,
        /// `I_p`.
        intensity: Spectrum,
    },
}

/// What the scene needs evaluated, decided once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Needs {
    /// Some light exists.
    pub lights: bool,
    /// Some material in use has a specular term, and there are lights.
    pub specular: bool,
}

/// How often each term was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TermCounts {
    /// Model evaluations.
    pub evaluations: u64,
    /// Light samples whose `N . L > 0` (diffuse terms).
    pub diffuse: u64,
    /// Specular terms.
    pub specular: u64,
    /// Light samples behind the surface or blocked: no contribution.
    pub unlit: u64,
}

impl TermCounts {
    /// Adds another count.
    pub fn add(&mut self, o: &TermCounts) {
        self.evaluations += o.evaluations;
        self.diffuse += o.diffuse;
        self.specular += o.specular;
        self.unlit += o.unlit;
    }
}

/// `f_att = min(1, 1 / (c1 + c2 d + c3 d^2))`; 1 where the denominator is not positive.
#[inline]
fn attenuate(c: DVec3, d: f64) -> f64 {
    let a = c.x + c.y * d + c.z * d * d;
    if a > 0.0 { (1.0 / a).min(1.0) } else { 1.0 }
}

/// The model, prepared for one scene and one spectral basis.
#[derive(Debug, Clone)]
pub struct LocalModel {
    basis: SpectralBasis,
    materials: Vec<SpectralMaterial>,
    lights: Vec<SpectralLight>,
    options: ModelOptions,
    needs: Needs,
    // Per material: `Ka I_a + Ke`; per material and light: `Kd I_p` and `Ks I_p` (the
    // products every evaluation would form, formed once).
    base: Vec<Spectrum>,
    kd_ip: Vec<Spectrum>,
    ks_ip: Vec<Spectrum>,
}

impl LocalModel {
    /// Prepares the model for `scene`: materials and lights in the basis's samples, and
    /// what the scene needs.
    #[must_use]
    pub fn new(scene: &Scene, basis: SpectralBasis, options: ModelOptions) -> Self {
        let materials: Vec<SpectralMaterial> = scene
            .materials()
            .iter()
            .map(|m| {
                let specular = m.is_specular();
                SpectralMaterial {
                    ka: basis.from_rgb(m.ka),
                    kd: basis.from_rgb(m.kd),
                    ks: if specular {
                        basis.from_rgb(m.ks)
                    } else {
                        Spectrum::zero(basis.samples())
                    },
                    ke: basis.from_rgb(m.ke),
                    // A negative exponent is meaningless (and would overflow): 0.
                    ns: m.ns.max(0.0),
                    specular,
                }
            })
            .collect();
        let lights: Vec<SpectralLight> = scene
            .lights()
            .iter()
            .map(|l| match *l {
                Light::Point {
                    position,
                    intensity,
                    attenuation,
                } => {
                    let attenuation = attenuation.as_dvec3();
                    SpectralLight::Point {
                        position: position.as_dvec3(),
                        intensity: basis.from_rgb(intensity),
                        attenuation,
                        constant: (attenuation.y == 0.0 && attenuation.z == 0.0)
                            .then(|| attenuate(attenuation, 0.0)),
                    }
                }
                Light::Directional {
                    direction,
                    intensity,
                } => SpectralLight::Directional {
                    to_light: -direction.as_dvec3().normalize_or_zero(),
                    intensity: basis.from_rgb(intensity),
                },
            })
            .collect();
        let used_specular = scene
            .faces()
            .iter()
            .any(|f| materials[f.material as usize].specular);
        let needs = Needs {
            lights: !lights.is_empty(),
            specular: used_specular && !lights.is_empty(),
        };
        let ambient = basis.from_rgb(scene.ambient());
        let intensity = |l: &SpectralLight| match l {
            SpectralLight::Point { intensity, .. }
            | SpectralLight::Directional { intensity, .. } => *intensity,
        };
        let base = materials.iter().map(|m| (m.ka * ambient) + m.ke).collect();
        let kd_ip = materials
            .iter()
            .flat_map(|m| lights.iter().map(|l| m.kd * intensity(l)))
            .collect();
        let ks_ip = materials
            .iter()
            .flat_map(|m| lights.iter().map(|l| m.ks * intensity(l)))
            .collect();
        Self {
            basis,
            materials,
            lights,
            options,
            needs,
            base,
            kd_ip,
            ks_ip,
        }
    }

    /// The same model with its lights in the view space of `camera` (positions `R (p -
    /// eye)`, directions `R d`), for evaluating at view-space points and normals: the same
    /// values, to rounding, with no per-point transform.
    #[must_use]
    pub fn in_view(&self, camera: &raster_core::Camera) -> LocalModel {
        let mut m = self.clone();
        for l in &mut m.lights {
            match l {
                SpectralLight::Point { position, .. } => *position = camera.to_view(*position),
                SpectralLight::Directional { to_light, .. } => {
                    *to_light = camera.dir_to_view(*to_light);
                }
            }
        }
        m
    }

    /// One part of the model, for shading each light's contribution apart (shadows):
    /// `Some(i)` keeps light `i` alone and drops the ambient and emitted term, `None` keeps
    /// that term and no light. The parts add up to the whole model (to rounding); what the
    /// scene needs (the specular term) is decided as for the whole.
    ///
    /// # Panics
    /// When light `i` does not exist.
    #[must_use]
    pub fn only_light(&self, light: Option<usize>) -> LocalModel {
        let n = self.lights.len();
        let mut m = self.clone();
        match light {
            Some(i) => {
                assert!(i < n, "light {i} of {n}");
                let samples = self.basis.samples();
                m.lights = vec![self.lights[i].clone()];
                m.base = vec![Spectrum::zero(samples); self.materials.len()];
                m.kd_ip = self.kd_ip.iter().skip(i).step_by(n).copied().collect();
                m.ks_ip = self.ks_ip.iter().skip(i).step_by(n).copied().collect();
            }
            None => {
                m.lights.clear();
                m.kd_ip.clear();
                m.ks_ip.clear();
                m.needs.lights = false;
                m.needs.specular = false;
            }
        }
        m
    }

    /// The spectral basis.
    #[must_use]
    pub fn basis(&self) -> &SpectralBasis {
        &self.basis
    }
    /// What the scene needs.
    #[must_use]
    pub fn needs(&self) -> Needs {
        self.needs
    }
    /// The options.
    #[must_use]
    pub fn options(&self) -> ModelOptions {
        self.options
    }
    /// The lights, in scene order.
    #[must_use]
    pub fn lights(&self) -> &[SpectralLight] {
        &self.lights
    }
    /// Material `m` of the scene.
    #[must_use]
    pub fn material(&self, m: u32) -> &SpectralMaterial {
        &self.materials[m as usize]
    }

    /// Unit direction from `point` to light `i`, and the distance (infinite for a
    /// directional light).
    #[must_use]
    #[inline]
    pub fn light_direction(&self, i: usize, point: DVec3) -> (DVec3, f64) {
        match &self.lights[i] {
            SpectralLight::Point { position, .. } => {
                let v = *position - point;
                let d = v.length();
                (if d > 0.0 { v / d } else { DVec3::ZERO }, d)
            }
            SpectralLight::Directional { to_light, .. } => (*to_light, f64::INFINITY),
        }
    }

    /// Light `i` as seen from `point`: the unit direction to it, the distance (infinite for a
    /// directional light), the attenuation `f_att` and the intensity `I_p` (for methods
    /// that use the model's lights without its terms, such as radiosity's first pass).
    #[must_use]
    pub fn light_at(&self, i: usize, point: DVec3) -> (DVec3, f64, f64, Spectrum) {
        match &self.lights[i] {
            SpectralLight::Point {
                position,
                intensity,
                attenuation,
                constant,
            } => {
                let v = *position - point;
                let d = v.length();
                let l = if d > 0.0 { v * (1.0 / d) } else { DVec3::ZERO };
                (
                    l,
                    d,
                    constant.unwrap_or_else(|| attenuate(*attenuation, d)),
                    *intensity,
                )
            }
            SpectralLight::Directional {
                to_light,
                intensity,
            } => (*to_light, f64::INFINITY, 1.0, *intensity),
        }
    }

    /// The local illumination leaving `point` toward the eye: material `material` (index
    /// into the scene's materials), unit `normal` on the viewer's side of the surface, unit
    /// `to_eye`. `lit(i, to_light, distance)` may block light `i` (shadow rays; return
    /// true to let it through).
    #[inline]
    pub fn evaluate(
        &self,
        material: u32,
        point: DVec3,
        normal: DVec3,
        to_eye: DVec3,
        mut lit: impl FnMut(usize, DVec3, f64) -> bool,
        counts: &mut TermCounts,
    ) -> Spectrum {
        self.evaluate_scaled(
            material,
            point,
            normal,
            to_eye,
            |i, l, d| if lit(i, l, d) { 1.0 } else { 0.0 },
            counts,
        )
    }

    /// [`LocalModel::evaluate`] with light `i` scaled by `light(i, to_light, distance)` in
    /// `[0, 1]` (0: blocked), for shadow rays that pass through transmissive surfaces. A
    /// scale of exactly 1 gives [`LocalModel::evaluate`]'s value bit for bit.
    #[inline]
    pub fn evaluate_scaled(
        &self,
        material: u32,
        point: DVec3,
        normal: DVec3,
        to_eye: DVec3,
        mut light: impl FnMut(usize, DVec3, f64) -> f32,
        counts: &mut TermCounts,
    ) -> Spectrum {
        counts.evaluations += 1;
        let m = &self.materials[material as usize];
        let mut c = self.base[material as usize];
        let row = material as usize * self.lights.len();
        let skip = self.options.skip_unneeded;
        if skip && !self.needs.lights {
            return c;
        }
        let specular = !(skip && (!self.needs.specular || !m.specular));
        for i in 0..self.lights.len() {
            let (l, d, att) = match &self.lights[i] {
                SpectralLight::Point {
                    position,
                    attenuation,
                    constant,
                    ..
                } => {
                    let v = *position - point;
                    let d = v.length();
                    if d == 0.0 {
                        counts.unlit += 1;
                        continue;
                    }
                    let f = constant.unwrap_or_else(|| attenuate(*attenuation, d));
                    (v * (1.0 / d), d, f)
                }
                SpectralLight::Directional { to_light, .. } => (*to_light, f64::INFINITY, 1.0),
            };
            let ndl = normal.dot(l);
            // NaN (a zero normal) counts as unlit.
            if ndl.is_nan() || ndl <= 0.0 {
                counts.unlit += 1;
                continue;
            }
            let pass = light(i, l, d);
            if pass <= 0.0 {
                counts.unlit += 1;
                continue;
            }
            counts.diffuse += 1;
            let w = (ndl * att) as f32 * pass;
            c = c.add_scaled(&self.kd_ip[row + i], w);
            if specular {
                let s = match self.options.specular {
                    SpecularModel::Phong => {
                        let r = normal * (2.0 * ndl) - l;
                        r.dot(to_eye)
                    }
                    SpecularModel::BlinnPhong => {
                        let h = (l + to_eye).normalize_or_zero();
                        normal.dot(h)
                    }
                };
                // R.V and N.H are cosines: at most 1 but for rounding, which a large exponent
                // would blow up.
                let s = s.min(1.0);
                if s > 0.0 {
                    counts.specular += 1;
                    let k = specular_power(s as f32, m.ns) * att as f32 * pass;
                    c = c.add_scaled(&self.ks_ip[row + i], k);
                }
            }
        }
        c
    }

    /// [`LocalModel::evaluate`] with every light unblocked, as linear RGB.
    #[must_use]
    pub fn evaluate_rgb(
        &self,
        material: u32,
        point: DVec3,
        normal: DVec3,
        to_eye: DVec3,
        counts: &mut TermCounts,
    ) -> Vec3 {
        let s = self.evaluate(material, point, normal, to_eye, |_, _, _| true, counts);
        self.basis.to_rgb(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raster_core::{Material, SceneBuilder};

    /// One face at the origin (normal +z) with `m`, and the given lights.
    fn scene(m: Material, lights: &[Light], ambient: Vec3) -> Scene {
        let mut b = SceneBuilder::new();
        let mat = b.material(m);
        let v = [Vec3::ZERO, Vec3::X, Vec3::Y].map(|p| b.position(p));
        b.face(&v, mat);
        for l in lights {
            b.light(*l);
        }
        b.ambient(ambient);
        b.build().unwrap()
    }

    fn material() -> Material {
        Material {
            name: "m".into(),
            ka: Vec3::new(0.2, 0.3, 0.4),
            kd: Vec3::new(0.5, 0.6, 0.7),
            ks: Vec3::new(0.9, 0.8, 0.7),
            ns: 10.0,
            ke: Vec3::new(0.01, 0.02, 0.03),
            illum: 2,
            ..Material::default()
        }
    }

    fn rgb(model: &LocalModel, p: DVec3, n: DVec3, v: DVec3) -> Vec3 {
        model.evaluate_rgb(0, p, n, v, &mut TermCounts::default())
    }

    #[test]
    fn each_term_against_hand_computed_values() {
        let light = Light::Point {
            position: Vec3::new(0.0, 3.0, 4.0),
            intensity: Vec3::new(1.0, 0.5, 2.0),
            attenuation: Vec3::new(0.5, 0.1, 0.02),
        };
        let s = scene(material(), &[light], Vec3::new(0.1, 0.2, 0.3));
        let model = LocalModel::new(&s, SpectralBasis::rgb(), ModelOptions::default());
        let (p, n) = (DVec3::ZERO, DVec3::Z);
        let v = DVec3::new(0.0, -3.0, 4.0) / 5.0; // the mirror direction of L
        let got = rgb(&model, p, n, v);
        // By hand: d = 5, L = (0, 0.6, 0.8), N.L = 0.8, f_att = 1 / (0.5 + 0.5 + 0.5) = 2/3,
        // R = 2 (N.L) N - L = (0, -0.6, 0.8) = V, so (R.V)^n = 1.
        let att = 1.0f32 / 1.5;
        let ia = Vec3::new(0.1, 0.2, 0.3);
        let ip = Vec3::new(1.0, 0.5, 2.0);
        let m = material();
        let want = m.ka * ia + m.ke + ip * att * (m.kd * 0.8 + m.ks);
        assert!((got - want).abs().max_element() < 1e-6, "{got} vs {want}");
        // Blinn-Phong: H = normalize(L + V) = +z, N.H = 1: the same value here.
        let blinn = LocalModel::new(
            &s,
            SpectralBasis::rgb(),
            ModelOptions {
                specular: SpecularModel::BlinnPhong,
                ..ModelOptions::default()
            },
        );
        assert!((rgb(&blinn, p, n, v) - want).abs().max_element() < 1e-6);
        // Off the mirror direction the exponent bites: V is R turned 30 degrees about x, so
        // (R.V)^n = cos(30)^10.
        let a = 30f64.to_radians();
        let r = DVec3::new(0.0, -0.6, 0.8);
        let v2 = DVec3::new(
            0.0,
            r.y * a.cos() - r.z * a.sin(),
            r.y * a.sin() + r.z * a.cos(),
        );
        let got = rgb(&model, p, n, v2);
        let spec = (a.cos() as f32).powf(10.0);
        assert!((specular_power(a.cos() as f32, 10.0) - spec).abs() < 1e-6);
        let want = m.ka * ia + m.ke + ip * att * (m.kd * 0.8 + m.ks * spec);
        assert!((got - want).abs().max_element() < 1e-6, "{got} vs {want}");
    }

    #[test]
    fn lights_behind_contribute_nothing_and_skipping_changes_nothing() {
        let behind = Light::Point {
            position: Vec3::new(0.0, 0.0, -2.0),
            intensity: Vec3::ONE,
            attenuation: Vec3::new(1.0, 0.0, 0.0),
        };
        let grazing = Light::Directional {
            direction: Vec3::new(0.0, -1.0, 0.0),
            intensity: Vec3::ONE,
        };
        let s = scene(material(), &[behind, grazing], Vec3::splat(0.25));
        let model = LocalModel::new(&s, SpectralBasis::rgb(), ModelOptions::default());
        let mut c = TermCounts::default();
        let got = model.evaluate_rgb(0, DVec3::ZERO, DVec3::Z, DVec3::Z, &mut c);
        let m = material();
        assert_eq!(got, m.ka * 0.25 + m.ke);
        assert_eq!((c.diffuse, c.specular, c.unlit), (0, 0, 2));
        // No lights: ambient and emission only, and nothing else evaluated.
        let dark = scene(material(), &[], Vec3::splat(0.5));
        let model = LocalModel::new(&dark, SpectralBasis::rgb(), ModelOptions::default());
        assert!(!model.needs().lights && !model.needs().specular);
        let mut c = TermCounts::default();
        assert_eq!(
            model.evaluate_rgb(0, DVec3::ZERO, DVec3::Z, DVec3::Z, &mut c),
            m.ka * 0.5 + m.ke
        );
        assert_eq!((c.diffuse, c.unlit), (0, 0));
        // No specular material (illum 1): the specular term is skipped, bit for bit the same.
        let matte = Material {
            illum: 1,
            ..material()
        };
        let light = Light::Point {
            position: Vec3::new(0.3, 1.0, 2.0),
            intensity: Vec3::ONE,
            attenuation: Vec3::new(1.0, 0.0, 0.0),
        };
        let s = scene(matte, &[light], Vec3::splat(0.1));
        let skip = LocalModel::new(&s, SpectralBasis::rgb(), ModelOptions::default());
        let all = LocalModel::new(
            &s,
            SpectralBasis::rgb(),
            ModelOptions {
                skip_unneeded: false,
                ..ModelOptions::default()
            },
        );
        assert!(!skip.needs().specular);
        let v = DVec3::new(0.1, 0.2, 1.0).normalize();
        let (mut c1, mut c2) = (TermCounts::default(), TermCounts::default());
        let a = skip.evaluate_rgb(0, DVec3::ZERO, DVec3::Z, v, &mut c1);
        let b = all.evaluate_rgb(0, DVec3::ZERO, DVec3::Z, v, &mut c2);
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits)
        );
        assert_eq!((c1.specular, c2.specular), (0, 1));
    }

    /// `f_att = min(1, 1 / (c1 + c2 d + c3 d^2))` where the denominator falls below 1: a
    /// light so close that the formula alone would brighten the surface beyond `I_p`.
    #[test]
    fn attenuation_is_clamped_to_one_near_the_light() {
        let m = Material {
            ka: Vec3::ZERO,
            ke: Vec3::ZERO,
            ks: Vec3::ZERO,
            kd: Vec3::new(0.2, 0.5, 0.8),
            ..Material::default()
        };
        let p = DVec3::new(0.25, 0.25, 0.0);
        // Light 0.5 above p: d = 0.5, N.L = 1. Distance-dependent: 0.1 + 0.2 * 0.5 + 0.3 *
        // 0.25 = 0.275, 1 / 0.275 = 3.6 unclamped. Constant: 1 / 0.25 = 4 unclamped. A
        // far one (d = 10) of the first kind, 1 / (0.1 + 2 + 30) = 1 / 32.1, unclamped.
        for (height, c, want_att) in [
            (0.5f32, Vec3::new(0.1, 0.2, 0.3), 1.0f64),
            (0.5, Vec3::new(0.25, 0.0, 0.0), 1.0),
            (10.0, Vec3::new(0.1, 0.2, 0.3), 1.0 / 32.1),
        ] {
            let light = Light::Point {
                position: Vec3::new(0.25, 0.25, height),
                intensity: Vec3::splat(2.0),
                attenuation: c,
            };
            let s = scene(m.clone(), &[light], Vec3::ZERO);
            let model = LocalModel::new(&s, SpectralBasis::rgb(), ModelOptions::default());
            let got = rgb(&model, p, DVec3::Z, DVec3::Z);
            let want = m.kd.as_dvec3() * 2.0 * want_att;
            assert!(
                (got.as_dvec3() - want).abs().max_element() < 1e-6 * want.max_element(),
                "{c}: {got} vs {want}"
            );
            // The same factor where radiosity asks for it.
            let (_, d, att, _) = model.light_at(0, p);
            assert!((d - f64::from(height)).abs() < 1e-6);
            // (The coefficients are f32: 1e-6 covers their rounding; 1 is exact.)
            assert!(
                (att - want_att).abs() <= 1e-6 * want_att,
                "{c}: f_att {att}"
            );
        }
    }

    /// The diffuse term against radiometry: a point light of radiant intensity `I` at
    /// distance `d` gives irradiance `E = I cos(theta) / d^2`; a Lambertian surface of
    /// reflectance `kd` (BRDF `kd / pi`) leaves radiance `L = kd E / pi`. With attenuation
    /// `[0, 0, 1]` the model's diffuse term is `kd I cos(theta) / d^2 = pi L`.
    #[test]
    fn diffuse_term_is_pi_times_the_radiance_of_a_lambertian_surface() {
        for (pos, i) in [
            (Vec3::new(0.0, 0.0, 2.0), 3.0f32),
            (Vec3::new(1.0, -2.0, 1.5), 7.5),
        ] {
            let light = Light::Point {
                position: pos,
                intensity: Vec3::splat(i),
                attenuation: Vec3::new(0.0, 0.0, 1.0),
            };
            let m = Material {
                ka: Vec3::ZERO,
                ke: Vec3::ZERO,
                ks: Vec3::ZERO,
                kd: Vec3::new(0.2, 0.5, 0.8),
                ..Material::default()
            };
            let s = scene(m.clone(), &[light], Vec3::ZERO);
            let model = LocalModel::new(&s, SpectralBasis::rgb(), ModelOptions::default());
            let p = DVec3::new(0.25, 0.25, 0.0);
            let got = rgb(&model, p, DVec3::Z, DVec3::Z);
            // Radiometry, independently.
            let to_light = pos.as_dvec3() - p;
            let d2 = to_light.length_squared();
            let cos = to_light.normalize().z;
            let e = f64::from(i) * cos / d2;
            let radiance = m.kd.as_dvec3() / std::f64::consts::PI * e;
            let want = radiance * std::f64::consts::PI;
            assert!(
                (got.as_dvec3() - want).abs().max_element() < 1e-6,
                "{got} vs {want}"
            );
        }
    }
}
