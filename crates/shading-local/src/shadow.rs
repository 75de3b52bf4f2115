//! Shadows in the local model over any visible set: how much of each light reaches the
//! visible point under every pixel centre ([`light_factors`]), and the shading with it
//! ([`Shader::shade_shadowed`]).
//!
//! The shading point of a pixel is its visible triangle's point under the pixel centre
//! ([`View::surface_at`], with its floating-point error bound), and its shadow ray toward
//! each light leaves from that point moved out of its error bounds
//! ([`raster_core::SurfacePoint::spawn_origin`], pbrt-v4's method), so no surface shadows
//! itself. Two ways to follow that ray:
//!
//! - [`Shadows::Raycast`], the seed's ray-casting application (Appel 1968): one shadow ray
//!   per light per pixel through the view's BVH ([`raster_core::Bvh::occluded`]); anything
//!   on it blocks the light, transmissive or not (the classic binary test).
//! - [`Shadows::OBuffer`]: the light's own O-buffer ([`LightOBuffer`]: every surface along
//!   each light ray, sampled at exactly these shading points, the irregular shadow map of
//!   Aila and Laine 2004), the light scaled by the product of `1 - d` (MTL dissolve, as
//!   `--transparency` composites) over the faces between the light and the point, so a
//!   transparent surface casts a shadow tinted by its `d`. The lists are those of the same
//!   rays by the same watertight test, so where every material is opaque the factors equal
//!   ray casting's bit for bit; an opaque face ends a list (counted).
//!
//! The shading: the model splits into its ambient and emitted part and one part per light
//! ([`LocalModel::only_light`]); each part is shaded by the shader's own shading (flat,
//! Gouraud or Phong: Gouraud interpolates each light's corner intensities apart) and the
//! image is the ambient part plus each light's part times its factor at the pixel. So flat
//! shading keeps one colour per face and light, and the shadow falls per pixel, at the
//! pixel's own point (a face is not lit or dark as a whole). The sum of the parts equals the
//! unshadowed image to rounding, not bit for bit: [`Shadows::None`] is the unshadowed
//! image itself. Cost: O(lights x pixels) shadow queries (ray casting O(log n) each; the
//! O-buffer O(points + covered cells + tests) per light) and (lights + 1) shading passes;
//! nothing with no lights. Parallel; the same image for any thread count. Degenerate input:
//! a pixel whose triangle has no plane along its ray (only ever a tie) and a point at a point
//! light itself are fully lit.

use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{Buffer, LightOBuffer, LightSource, Report, View, VisibleSet};

use crate::model::{LocalModel, SpectralLight};
use crate::shade::{Shaded, Shader};

/// Which shadows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shadows {
    /// No shadows: every light reaches every point.
    #[default]
    None,
    /// One shadow ray per light per pixel through the BVH; any surface blocks.
    Raycast,
    /// The light's O-buffer at the shading points; light scaled by `1 - d` per surface.
    OBuffer,
}

/// How much of each light reaches each pixel's visible point.
#[derive(Debug, Clone, PartialEq)]
pub struct LightFactors {
    /// Per light (scene order), per pixel, in `[0, 1]`: 1 where lit or where no surface is.
    pub factors: Vec<Buffer<f32>>,
    /// Counters: shading points, shadow rays, the O-buffer's list entries and tests.
    pub report: Report,
}

/// The light factors of `visible` (a visible set of `view`) toward every light of `model`
/// (a model of the view's scene, in world space), by `shadows`. [`Shadows::None`] and a
/// scene without lights do no shadow work.
///
/// # Panics
/// When `visible` is not the size of `view`.
#[must_use]
pub fn light_factors(
    view: &View<'_>,
    visible: &VisibleSet,
    model: &LocalModel,
    shadows: Shadows,
) -> LightFactors {
    let (w, h) = (visible.width(), visible.height());
    let lights = model.in_view(view.camera());
    let n_lights = lights.lights().len();
    let mut report = Report::default();
    if shadows == Shadows::None || n_lights == 0 {
        report.add("shadow_points", 0);
        return LightFactors {
            factors: vec![Buffer::new(w, h, 1.0); n_lights],
            report,
        };
    }
    let vis = visible.with_surface(view);
    let vis = vis.as_ref();
    let tris = vis.triangles().expect("attached above").as_slice();
    // The shading points: pixel index and surface point.
    let points: Vec<(u32, raster_core::SurfacePoint)> = (0..w * h)
        .into_par_iter()
        .filter_map(|p| {
            let t = tris[p as usize];
            if t == NO_TRIANGLE {
                return None;
            }
            view.surface_at(p % w, p / w, t).map(|sp| (p, sp))
        })
        .collect();
    report.add("shadow_points", points.len() as u64);
    let scene = view.scene();
    let transmit: Vec<f32> = (0..scene.face_count() as u32)
        .map(|f| 1.0 - scene.face_material(f).dissolve.clamp(0.0, 1.0))
        .collect();
    // Ray casting needs the view's BVH (built here, outside the parallel passes); the
    // O-buffer only the triangles.
    let bvh = (shadows == Shadows::Raycast).then(|| view.bvh());
    let set = (shadows == Shadows::OBuffer).then(|| view.triangle_set());
    let (mut rays, mut entries, mut tests, mut skipped, mut pairs) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut factors = Vec::with_capacity(n_lights);
    for (i, light) in lights.lights().iter().enumerate() {
        let source = match light {
            SpectralLight::Point { position, .. } => LightSource::Point(*position),
            SpectralLight::Directional { to_light, .. } => LightSource::Directional(*to_light),
        };
        // Each point's shadow-ray origin; None at a point light itself.
        let origins: Vec<Option<glam::DVec3>> = points
            .par_iter()
            .map(|(_, sp)| {
                let (l, d) = lights.light_direction(i, sp.point);
                (d > 0.0).then(|| sp.spawn_origin(l))
            })
            .collect();
        let mut f = Buffer::new(w, h, 1.0f32);
        let out = f.as_mut_slice();
        match (shadows, &set) {
            (Shadows::OBuffer, Some(set)) => {
                let (kept, os): (Vec<u32>, Vec<glam::DVec3>) = points
                    .iter()
                    .zip(&origins)
                    .filter_map(|((p, _), o)| o.map(|o| (*p, o)))
                    .unzip();
                let ob = LightOBuffer::build(source, &os, &set.vertices, &set.faces, |face| {
                    transmit[face as usize] == 0.0
                });
                let s = ob.stats();
                entries += s.entries;
                tests += s.tests;
                skipped += s.skipped;
                pairs += s.pairs;
                let light: Vec<f32> = (0..kept.len())
                    .into_par_iter()
                    .map(|k| ob.transmittance(k, |face| transmit[face as usize]))
                    .collect();
                for (&p, l) in kept.iter().zip(light) {
                    out[p as usize] = l;
                }
            }
            _ => {
                let bvh = bvh.expect("built for ray casting");
                let lit: Vec<(u32, bool)> = points
                    .par_iter()
                    .zip(&origins)
                    .filter_map(|((p, _), o)| {
                        let o = (*o)?;
                        let (dir, tmax) = source.shadow_ray(o);
                        Some((*p, !bvh.occluded(o, dir, 0.0, tmax, None)))
                    })
                    .collect();
                rays += lit.len() as u64;
                for (p, l) in lit {
                    out[p as usize] = if l { 1.0 } else { 0.0 };
                }
            }
        }
        factors.push(f);
    }
    report.add("shadow_rays", rays);
    report.add("light_buffer_pairs", pairs);
    report.add("light_buffer_tests", tests);
    report.add("light_list_entries", entries);
    report.add("light_tests_skipped", skipped);
    LightFactors { factors, report }
}

impl Shader {
    /// Shades `visible` as [`Shader::shade`] does, with shadows: the ambient and emitted
    /// part plus each light's part times its [`light_factors`] at the pixel (the module
    /// doc). [`Shadows::None`], or a scene without lights, is [`Shader::shade`]'s image.
    ///
    /// # Panics
    /// When `visible` is not the size of `view`.
    #[must_use]
    pub fn shade_shadowed(
        &self,
        view: &View<'_>,
        visible: &VisibleSet,
        shadows: Shadows,
    ) -> Shaded {
        let n_lights = self.model().lights().len();
        if shadows == Shadows::None || n_lights == 0 {
            return self.shade(view, visible);
        }
        let vis = visible.with_surface(view);
        let vis = vis.as_ref();
        let lf = light_factors(view, vis, self.model(), shadows);
        let ambient = self
            .with_model(self.model().only_light(None))
            .shade(view, vis);
        let mut image = ambient.image;
        let mut evaluations = ambient.report.get("model_evaluations").unwrap_or(0);
        for (i, f) in lf.factors.iter().enumerate() {
            let part = self
                .with_model(self.model().only_light(Some(i)))
                .shade(view, vis);
            evaluations += part.report.get("model_evaluations").unwrap_or(0);
            image
                .as_mut_slice()
                .par_iter_mut()
                .zip(part.image.as_slice())
                .zip(f.as_slice())
                .for_each(|((px, c), &k)| {
                    if k > 0.0 {
                        for j in 0..3 {
                            px[j] += c[j] * k;
                        }
                    }
                });
        }
        let mut report = Report::default();
        report.add("pixels", ambient.report.get("pixels").unwrap_or(0));
        report.add("model_evaluations", evaluations);
        report.add("lights", n_lights as u64);
        report.add("shading_passes", n_lights as u64 + 1);
        report.counters.extend(lf.report.counters);
        Shaded { image, report }
    }

    /// [`Shader::shade_layers`] (transparency through the O-buffer's layers) with every
    /// layer shaded by [`Shader::shade_shadowed`]: each layer's surfaces get their own
    /// shadows.
    ///
    /// # Panics
    /// When a layer is not the size of `view`.
    #[must_use]
    pub fn shade_layers_shadowed(
        &self,
        view: &View<'_>,
        layers: &[VisibleSet],
        shadows: Shadows,
    ) -> Shaded {
        self.composite_layers(view, layers, |layer| {
            self.shade_shadowed(view, layer, shadows)
        })
    }
}
