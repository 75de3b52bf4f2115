//! The recursive ray tracer of Whitted (1980): `I = I_local + k_r I_R + k_t I_T`, with the
//! local term of shading-local's model at every hit, shadow rays toward every light, and
//! reflection and refraction rays from the MTL fields:
//!
//! | `illum` | reflection weight | refraction weight |
//! |---|---|---|
//! | 3 | `Ks` | none |
//! | 4, 6 | `Ks` (Fresnel `F` with [`TraceOptions::fresnel`]) | `1 - d` (`(1 - F)(1 - d)`) |
//! | 7 | `F`, the exact unpolarised dielectric reflectance | `(1 - F)(1 - d)` |
//! | other | none | none |
//!
//! Refraction follows Snell's law with `Ni` inside and 1 outside; the geometric normal's
//! winding says which side a ray is on (entering when it meets the front). Total internal
//! reflection sends the refraction weight into the reflection. Transmissive surfaces
//! (`illum` 4, 6, 7 with `d < 1`) block shadow rays unless
//! [`TraceOptions::shadow_transmission`] attenuates by `1 - d` per surface crossed (not
//! physical: no caustics, no refraction of the shadow ray).
//!
//! Termination (the seed's three): a ray at depth [`TraceOptions::max_depth`] gets its local
//! term and spawns nothing (the primary ray is depth 0); a ray whose weight (the product of
//! the weights along its path, largest wavelength sample) falls below
//! [`TraceOptions::min_weight`] is not traced (adaptive depth control); a ray that hits
//! nothing returns black. Secondary rays leave from the hit point moved out of its
//! floating-point error bounds ([`raster_core::SurfacePoint::spawn_origin`], pbrt-v4's
//! method), never by a fixed epsilon, so no surface shadows or reflects itself.
//!
//! Cost: O(pixels x samples x rays per path x log triangles) on the view's BVH. Everything is
//! traced in view space (the view's BVH and the model's lights moved there once), each pixel
//! independently, in bands of rows in parallel: bitwise the same image for any thread count.
//! What a scene does not need is decided once ([`Needs`]): no reflective material, no
//! reflection rays; no transmissive one, no refraction rays; no lights, no shadow rays.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use raster_core::{
    Buffer, Bvh, CornerNormals, Frustum, Hit, LeafList, NormalSource, NormalWeighting,
    PrimaryBounds, Report, Scene, SurfacePoint, View,
};
use shading_local::model::SpectralLight;
use shading_local::{LocalModel, ModelOptions, SpectralBasis, Spectrum, TermCounts};

use crate::optics::{fresnel_dielectric, reflect, refract};
use crate::sample;

/// Pixels on a side of a tile (primary rays traverse the BVH together).
const TILE: u32 = 16;
/// Pixels on a side of a block (shadow rays toward one light traverse it together).
const BLOCK: u32 = 4;

/// Everything that decides a traced image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// Bounces: the primary ray is depth 0; a ray at this depth spawns nothing.
    pub max_depth: u32,
    /// Rays whose weight falls below this are not traced (0: no cut-off).
    pub min_weight: f32,
    /// Samples per pixel, stratified (1: the pixel centre).
    pub spp: u32,
    /// Adaptive supersampling: one sample at each pixel centre, then `spp` (at least 4)
    /// stratified samples only where a neighbour differs by more than
    /// [`TraceOptions::adaptive_threshold`].
    pub adaptive: bool,
    /// Largest difference of linear RGB (any channel) to an 8-neighbour left unrefined.
    pub adaptive_threshold: f32,
    /// `illum` 4 and 6 weighted by Fresnel reflectance as `illum` 7 is.
    pub fresnel: bool,
    /// Shadow rays pass transmissive surfaces, attenuated by `1 - d` each (non-physical).
    pub shadow_transmission: bool,
    /// Where shading normals come from (interpolated at the hit by its barycentrics).
    pub normals: NormalSource,
    /// Crease angle for vertex normals, degrees.
    pub crease: Option<f64>,
    /// Wavelength samples, 3 (RGB) to 9.
    pub samples: usize,
    /// The local model's options (specular form; its own skipping).
    pub model: ModelOptions,
    /// Skip the rays a scene cannot need (never changes the image) and cut rays below
    /// [`TraceOptions::min_weight`]; off, every ray is traced, the weight cut-off ignored
    /// (the reference the skipping is tested against).
    pub skip_unneeded: bool,
    /// Seed of the sample positions.
    pub seed: u64,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            max_depth: 5,
            min_weight: 1e-3,
            spp: 1,
            adaptive: false,
            adaptive_threshold: 0.05,
            fresnel: false,
            shadow_transmission: false,
            normals: NormalSource::Vertex(NormalWeighting::Angle),
            crease: Some(60.0),
            samples: 3,
            model: ModelOptions::default(),
            skip_unneeded: true,
            seed: 0x5eed,
        }
    }
}

/// A request the tracer cannot honour.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TraceError {
    /// Wavelength samples out of range.
    #[error("{0}")]
    Samples(#[from] shading_local::SampleCountError),
    /// No samples.
    #[error("samples per pixel must be at least 1")]
    NoSamples,
    /// Too many samples.
    #[error("samples per pixel must be at most {max}, not {0}", max = MAX_SPP)]
    TooManySamples(u32),
    /// Too deep.
    #[error("the maximum depth must be at most {max}, not {0}", max = MAX_DEPTH)]
    TooDeep(u32),
    /// A weight threshold that is negative or not a number.
    #[error("the minimum weight must be a number at least 0, not {0}")]
    BadWeight(f32),
    /// An adaptive threshold that is negative or not a number.
    #[error("the adaptive threshold must be a number at least 0, not {0}")]
    BadThreshold(f32),
}

/// Most samples per pixel.
pub const MAX_SPP: u32 = 4096;
/// Deepest recursion.
pub const MAX_DEPTH: u32 = 64;

/// What the scene needs traced, decided once from its materials and lights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Needs {
    /// Some face's material reflects (`illum` 3, 4, 6 with `Ks` not zero, or 7).
    pub reflection: bool,
    /// Some face's material transmits (`illum` 4, 6, 7 with `d < 1`).
    pub refraction: bool,
    /// Some light exists.
    pub shadows: bool,
}

/// Rays by kind and why paths ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RayCounts {
    /// Rays from the eye.
    pub primary: u64,
    /// Rays toward lights.
    pub shadow: u64,
    /// Mirror rays.
    pub reflection: u64,
    /// Refracted rays.
    pub refraction: u64,
    /// Refractions that reflected totally instead.
    pub total_internal: u64,
    /// Rays not traced: weight below the threshold.
    pub cut_by_weight: u64,
    /// Hits at the maximum depth that would have spawned rays.
    pub cut_by_depth: u64,
    /// Rays that hit nothing.
    pub misses: u64,
    /// Secondary rays whose closest hit is the triangle they leave (should be 0).
    pub self_hits: u64,
    /// Pixels refined by adaptive supersampling.
    pub refined_pixels: u64,
    /// The local model's terms.
    pub terms: TermCounts,
}

impl RayCounts {
    fn add(&mut self, o: &RayCounts) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.reflection += o.reflection;
        self.refraction += o.refraction;
        self.total_internal += o.total_internal;
        self.cut_by_weight += o.cut_by_weight;
        self.cut_by_depth += o.cut_by_depth;
        self.misses += o.misses;
        self.self_hits += o.self_hits;
        self.refined_pixels += o.refined_pixels;
        self.terms.add(&o.terms);
    }

    /// Every ray traced.
    #[must_use]
    pub fn rays(&self) -> u64 {
        self.primary + self.shadow + self.reflection + self.refraction
    }

    /// As a report (counter names for tables and the command line).
    #[must_use]
    pub fn report(&self) -> Report {
        let mut r = Report::default();
        for (k, v) in [
            ("primary_rays", self.primary),
            ("shadow_rays", self.shadow),
            ("reflection_rays", self.reflection),
            ("refraction_rays", self.refraction),
            ("total_internal_reflections", self.total_internal),
            ("cut_by_weight", self.cut_by_weight),
            ("cut_by_depth", self.cut_by_depth),
            ("misses", self.misses),
            ("self_hits", self.self_hits),
            ("refined_pixels", self.refined_pixels),
            ("model_evaluations", self.terms.evaluations),
            ("specular_terms", self.terms.specular),
        ] {
            r.add(k, v);
        }
        r
    }
}

/// A traced image.
#[derive(Debug, Clone, PartialEq)]
pub struct Traced {
    /// Linear RGB per pixel, not clamped.
    pub image: Buffer<[f32; 3]>,
    /// Rays by kind.
    pub counts: RayCounts,
}

/// How one material bends and mirrors light.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Optic {
    /// Mirror weight `Ks` (illum 3, 4, 6 without the Fresnel option).
    ks: Option<Spectrum>,
    /// Reflection weighted by Fresnel reflectance (illum 7, or 4 and 6 with the option).
    fresnel: bool,
    /// `1 - d` for transmissive materials, else 0.
    transmit: f32,
    /// `Ni`.
    ni: f64,
}

/// The ray tracer of one scene, prepared once (model, normals, optics) for any number of
/// views.
#[derive(Debug, Clone)]
pub struct Tracer {
    model: LocalModel,
    normals: CornerNormals,
    optics: Vec<Optic>,
    /// `1 - d` of each face's material where it transmits, else 0 (shadow rays).
    face_transmit: Vec<f32>,
    face_material: Vec<u32>,
    needs: Needs,
    options: TraceOptions,
}

/// The primary ray through image point `(px, py)`: the view's ray, between the near and far
/// planes (the ray of visibility-image's ray casting at pixel centres, so the depth-0
/// visible set is the same, bit for bit).
#[must_use]
#[inline]
pub fn primary_hit(view: &View<'_>, bvh: &Bvh, px: f64, py: f64) -> Option<Hit> {
    let (o, d) = view.ray_through(px, py);
    let c = view.camera();
    bvh.closest_hit(o, d, c.near(), c.far())
}

/// Per view: what a path needs to look up.
struct Ctx<'a> {
    view: &'a View<'a>,
    bvh: &'a Bvh,
    /// The primary rays' projected bounds of the triangles ([`Bvh::primary_bounds`]).
    primary: &'a PrimaryBounds,
    model: LocalModel,
}

impl Tracer {
    /// Prepares ray tracing of `scene`.
    ///
    /// # Errors
    /// [`TraceError`] for options out of range: no samples or more than the cap, a depth over
    /// the cap, a negative or NaN weight or threshold, a wavelength sample count outside 3 to 9.
    pub fn new(scene: &Scene, options: TraceOptions) -> Result<Self, TraceError> {
        if options.spp == 0 {
            return Err(TraceError::NoSamples);
        }
        if options.spp > MAX_SPP {
            return Err(TraceError::TooManySamples(options.spp));
        }
        if options.max_depth > MAX_DEPTH {
            return Err(TraceError::TooDeep(options.max_depth));
        }
        if options.min_weight.is_nan() || options.min_weight < 0.0 {
            return Err(TraceError::BadWeight(options.min_weight));
        }
        if options.adaptive_threshold.is_nan() || options.adaptive_threshold < 0.0 {
            return Err(TraceError::BadThreshold(options.adaptive_threshold));
        }
        let basis = SpectralBasis::new(options.samples)?;
        let optics: Vec<Optic> = scene
            .materials()
            .iter()
            .map(|m| {
                let transmissive = matches!(m.illum, 4 | 6 | 7) && m.dissolve < 1.0;
                let fresnel = m.illum == 7 || (options.fresnel && matches!(m.illum, 4 | 6));
                let ks = (matches!(m.illum, 3 | 4 | 6) && !fresnel && m.ks != Vec3::ZERO)
                    .then(|| basis.from_rgb(m.ks));
                Optic {
                    ks,
                    fresnel,
                    transmit: if transmissive {
                        (1.0 - m.dissolve).clamp(0.0, 1.0)
                    } else {
                        0.0
                    },
                    ni: if m.ni.is_finite() && m.ni > 0.0 {
                        f64::from(m.ni)
                    } else {
                        1.0
                    },
                }
            })
            .collect();
        let face_material: Vec<u32> = scene.faces().iter().map(|f| f.material).collect();
        let used =
            |f: &dyn Fn(&Optic) -> bool| face_material.iter().any(|&m| f(&optics[m as usize]));
        let needs = Needs {
            reflection: used(&|o| o.ks.is_some() || o.fresnel),
            refraction: used(&|o| o.transmit > 0.0),
            shadows: !scene.lights().is_empty(),
        };
        Ok(Self {
            model: LocalModel::new(scene, basis, options.model),
            normals: CornerNormals::compute(scene, options.normals, options.crease),
            face_transmit: face_material
                .iter()
                .map(|&m| optics[m as usize].transmit)
                .collect(),
            optics,
            face_material,
            needs,
            options,
        })
    }

    /// What the scene needs traced.
    #[must_use]
    pub fn needs(&self) -> Needs {
        self.needs
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &TraceOptions {
        &self.options
    }

    /// The local model (in world space).
    #[must_use]
    pub fn model(&self) -> &LocalModel {
        &self.model
    }

    /// Traces `view`.
    #[must_use]
    pub fn render(&self, view: &View<'_>) -> Traced {
        self.render_with_progress(view, &|_| {})
    }

    /// Traces `view`, calling `progress(rows)` as bands of rows finish (for a progress bar;
    /// called from worker threads).
    #[must_use]
    pub fn render_with_progress(&self, view: &View<'_>, progress: &(dyn Fn(u64) + Sync)) -> Traced {
        let ctx = Ctx {
            view,
            bvh: view.bvh(),
            primary: view.bvh().primary_bounds(view.camera().is_perspective()),
            model: self.model.in_view(view.camera()),
        };
        let (w, h) = (view.width(), view.height());
        let first = if self.options.adaptive {
            1
        } else {
            self.options.spp
        };
        let (mut image, mut counts) = self.pass(&ctx, progress, &|_, _| first, None);
        if self.options.adaptive {
            let base = image.clone();
            let at = |x: u32, y: u32| base.as_slice()[(y * w + x) as usize];
            let n = self.options.spp.max(4);
            let t = self.options.adaptive_threshold;
            let differs = |x: u32, y: u32| {
                let p = at(x, y);
                (y.saturating_sub(1)..=(y + 1).min(h - 1)).any(|ny| {
                    (x.saturating_sub(1)..=(x + 1).min(w - 1)).any(|nx| {
                        let q = at(nx, ny);
                        (0..3).any(|k| (p[k] - q[k]).abs() > t)
                    })
                })
            };
            let (refined, more) = self.pass(
                &ctx,
                &|_| {},
                &|x, y| if differs(x, y) { n } else { 0 },
                Some(&base),
            );
            image = refined;
            counts.add(&more);
        }
        Traced { image, counts }
    }

    /// One pass over the image: bands of [`TILE`] rows in parallel, tiles of [`TILE`] x
    /// [`TILE`] pixels whose primary rays share one BVH traversal ([`Bvh::leaves_in`]),
    /// refined per block of [`BLOCK`] x [`BLOCK`] pixels, whose shadow rays toward each light
    /// share another ([`Frustum::toward_point`], [`Frustum::along`]). `samples(x, y)` is the
    /// number of samples of a pixel; 0 keeps `keep`'s value.
    fn pass(
        &self,
        ctx: &Ctx<'_>,
        progress: &(dyn Fn(u64) + Sync),
        samples: &(dyn Fn(u32, u32) -> u32 + Sync),
        keep: Option<&Buffer<[f32; 3]>>,
    ) -> (Buffer<[f32; 3]>, RayCounts) {
        let (w, h) = (ctx.view.width(), ctx.view.height());
        let mut image = Buffer::new(w, h, [0.0f32; 3]);
        let band = (TILE * w) as usize;
        let counts = image
            .as_mut_slice()
            .par_chunks_mut(band.max(1))
            .enumerate()
            .map(|(b, rows)| {
                let mut c = RayCounts::default();
                let y0 = b as u32 * TILE;
                let y1 = (y0 + TILE).min(h) - 1;
                let mut scratch = Scratch::default();
                for x0 in (0..w).step_by(TILE as usize) {
                    let x1 = (x0 + TILE).min(w) - 1;
                    self.tile(
                        ctx,
                        [x0, y0, x1, y1],
                        samples,
                        keep,
                        rows,
                        &mut scratch,
                        &mut c,
                    );
                }
                progress(u64::from(y1 - y0 + 1));
                c
            })
            .reduce(RayCounts::default, |mut a, b| {
                a.add(&b);
                a
            });
        (image, counts)
    }

    /// The pixels of one tile (`rows` is its band of the image, from row `t[1]`).
    #[allow(clippy::too_many_arguments)]
    fn tile(
        &self,
        ctx: &Ctx<'_>,
        t: [u32; 4],
        samples: &(dyn Fn(u32, u32) -> u32 + Sync),
        keep: Option<&Buffer<[f32; 3]>>,
        rows: &mut [[f32; 3]],
        s: &mut Scratch,
        c: &mut RayCounts,
    ) {
        let [x0, y0, x1, y1] = t;
        let w = ctx.view.width();
        let (near, far) = (ctx.view.camera().near(), ctx.view.camera().far());
        let mut any = false;
        let mut centres = true;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let n = samples(x, y);
                any |= n > 0;
                centres &= n <= 1;
                if n == 0 {
                    rows[((y - y0) * w + x) as usize] =
                        keep.map_or([0.0; 3], |k| k.as_slice()[(y * w + x) as usize]);
                }
            }
        }
        if !any {
            return;
        }
        let frustum = |a: u32, b: u32, e: u32, f: u32| {
            if centres {
                ctx.view.tile_frustum(a, b, e, f)
            } else {
                area_frustum(ctx.view, a, b, e, f)
            }
        };
        ctx.bvh
            .leaves_in(&frustum(x0, y0, x1, y1), near, far, &mut s.tile);
        // The tile's primary hits, block by block, pixel by pixel, sample by sample.
        s.hits.clear();
        s.pixels.clear();
        s.blocks.clear();
        for by in (y0..=y1).step_by(BLOCK as usize) {
            for bx in (x0..=x1).step_by(BLOCK as usize) {
                let (ex, ey) = ((bx + BLOCK - 1).min(x1), (by + BLOCK - 1).min(y1));
                s.tile.filter(&frustum(bx, by, ex, ey), &mut s.block);
                let (p0, h0) = (s.pixels.len(), s.hits.len());
                for y in by..=ey {
                    for x in bx..=ex {
                        let n = samples(x, y);
                        if n == 0 {
                            continue;
                        }
                        if keep.is_some() {
                            c.refined_pixels += 1;
                        }
                        s.pixels.push((x, y, n));
                        for i in 0..n {
                            let (px, py) = sample::position(self.options.seed, x, y, i, n);
                            let (o, d) = ctx.view.ray_through(px, py);
                            c.primary += 1;
                            let hit = if s.block.is_empty() {
                                None
                            } else {
                                ctx.bvh
                                    .closest_hit_in(&s.block, o, d, near, far, Some(ctx.primary))
                            };
                            s.hits.push(hit.map(|hit| self.info(ctx, hit, d)));
                        }
                    }
                }
                s.blocks.push((p0..s.pixels.len(), h0..s.hits.len()));
            }
        }
        // Shadow rays: one traversal per light for the tile, filtered per block.
        let mut tile_lists = std::mem::take(&mut s.tile_shadows);
        let mut block_lists = std::mem::take(&mut s.shadows);
        let hits = std::mem::take(&mut s.hits);
        self.shadow_lists(ctx, &hits, None, &mut tile_lists, s);
        let zero = Spectrum::zero(self.model.basis().samples());
        for b in 0..s.blocks.len() {
            let (pr, hr) = s.blocks[b].clone();
            self.shadow_lists(
                ctx,
                &hits[hr.clone()],
                Some(&tile_lists),
                &mut block_lists,
                s,
            );
            let mut k = hr.start;
            for p in pr {
                let (x, y, n) = s.pixels[p];
                let mut sum = zero;
                for _ in 0..n {
                    sum = sum
                        + match &hits[k] {
                            Some(info) => self.shade(ctx, info, 0, 1.0, Some(&block_lists), c),
                            None => {
                                c.misses += 1;
                                zero
                            }
                        };
                    k += 1;
                }
                let rgb = self.model.basis().to_rgb(&(sum * (1.0 / n as f32)));
                rows[((y - y0) * w + x) as usize] = rgb.to_array();
            }
        }
        s.hits = hits;
        s.tile_shadows = tile_lists;
        s.shadows = block_lists;
    }

    /// Per light, the leaves the shadow rays of `hits` can reach (for every hit the light is
    /// in front of): one traversal from the root, or a filter of `parent`'s lists. None for
    /// a light whose rays do not fit one frustum (they are traced one by one).
    fn shadow_lists(
        &self,
        ctx: &Ctx<'_>,
        hits: &[Option<HitInfo>],
        parent: Option<&[Option<LeafList>]>,
        out: &mut Vec<Option<LeafList>>,
        s: &mut Scratch,
    ) {
        let lights = ctx.model.lights();
        for l in out.iter_mut() {
            if let Some(l) = l.take() {
                s.spare.push(l);
            }
        }
        out.resize_with(lights.len(), || None);
        for (i, light) in lights.iter().enumerate() {
            s.origins.clear();
            for info in hits.iter().flatten() {
                let (l, _) = light_towards(light, info.sp.point);
                if info.ns.dot(l) > 0.0 {
                    s.origins.push(info.sp.spawn_origin(l));
                }
            }
            let frustum = match light {
                _ if s.origins.is_empty() => None,
                SpectralLight::Point { position, .. } => {
                    Frustum::toward_point(*position, &s.origins)
                }
                SpectralLight::Directional { to_light, .. } => {
                    Frustum::along(*to_light, &s.origins)
                }
            };
            out[i] = frustum.map(|f| {
                let mut list = s.spare.pop().unwrap_or_default();
                match parent.and_then(|p| p[i].as_ref()) {
                    Some(p) => p.filter(&f, &mut list),
                    None => ctx
                        .bvh
                        .leaves_in(&f, f64::NEG_INFINITY, f64::INFINITY, &mut list),
                }
                list
            });
        }
    }

    /// Where a ray met a surface, ready to shade.
    fn info(&self, ctx: &Ctx<'_>, hit: Hit, dir: DVec3) -> HitInfo {
        let scene = ctx.view.scene();
        let sp = ctx.bvh.surface(&hit);
        let d = dir.normalize();
        let entering = d.dot(sp.normal) < 0.0;
        let facing = if entering { sp.normal } else { -sp.normal };
        // The shading normal: the corner normals by the hit's barycentrics, in view space,
        // on the side the ray comes from.
        let cn = self.normals.triangle(scene, hit.triangle);
        let (b1, b2) = (hit.u, hit.v);
        let world =
            cn[0].as_dvec3() * (1.0 - b1 - b2) + cn[1].as_dvec3() * b1 + cn[2].as_dvec3() * b2;
        let mut ns = ctx.view.camera().dir_to_view(world).normalize_or_zero();
        if ns == DVec3::ZERO {
            ns = facing;
        } else if ns.dot(facing) < 0.0 {
            ns = -ns;
        }
        HitInfo {
            triangle: hit.triangle,
            sp,
            d,
            entering,
            facing,
            ns,
            material: self.face_material[hit.face as usize],
        }
    }

    /// Radiance along a secondary ray.
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &self,
        ctx: &Ctx<'_>,
        origin: DVec3,
        dir: DVec3,
        depth: u32,
        weight: f32,
        leaving: u32,
        c: &mut RayCounts,
    ) -> Spectrum {
        let Some(hit) = ctx.bvh.closest_hit(origin, dir, 0.0, f64::INFINITY) else {
            c.misses += 1;
            return Spectrum::zero(self.model.basis().samples());
        };
        if hit.triangle == leaving {
            c.self_hits += 1;
        }
        let info = self.info(ctx, hit, dir);
        self.shade(ctx, &info, depth, weight, None, c)
    }

    /// Whether light `i` reaches the point of `info` (1), is blocked (0) or, with
    /// [`TraceOptions::shadow_transmission`], how much of it passes; `shadows` may hold the
    /// leaves its ray can reach.
    fn light_passes(
        &self,
        ctx: &Ctx<'_>,
        info: &HitInfo,
        i: usize,
        l: DVec3,
        dist: f64,
        shadows: Option<&[Option<LeafList>]>,
    ) -> f32 {
        let o = info.sp.spawn_origin(l);
        let (sdir, tmax) = match &ctx.model.lights()[i] {
            SpectralLight::Point { position, .. } if dist.is_finite() => (*position - o, 1.0),
            _ => (l, f64::INFINITY),
        };
        if self.options.shadow_transmission {
            // Each face once: a ray through a face's own diagonal meets both its triangles.
            return ctx
                .bvh
                .transmittance(o, sdir, 0.0, tmax, |f| self.face_transmit[f as usize]);
        }
        let blocked = match shadows.and_then(|s| s.get(i)).and_then(Option::as_ref) {
            Some(list) => {
                // The surface's own plane, turned toward the light: nothing behind it can
                // block a ray leaving it.
                let n = info.sp.normal;
                let m = if n.dot(sdir) >= 0.0 { n } else { -n };
                ctx.bvh
                    .occluded_in_front(list, o, sdir, 0.0, tmax, None, Some(m))
            }
            None => ctx.bvh.occluded(o, sdir, 0.0, tmax, None),
        };
        if blocked { 0.0 } else { 1.0 }
    }

    /// The local term at a hit plus what its reflection and refraction rays bring.
    fn shade(
        &self,
        ctx: &Ctx<'_>,
        info: &HitInfo,
        depth: u32,
        weight: f32,
        shadows: Option<&[Option<LeafList>]>,
        c: &mut RayCounts,
    ) -> Spectrum {
        let samples = self.model.basis().samples();
        let (sp, d, ns, facing, material) = (&info.sp, info.d, info.ns, info.facing, info.material);
        let shadow_rays = &mut c.shadow;
        let local = ctx.model.evaluate_scaled(
            material,
            sp.point,
            ns,
            -d,
            |i, l, dist| {
                *shadow_rays += 1;
                self.light_passes(ctx, info, i, l, dist, shadows)
            },
            &mut c.terms,
        );
        let optic = self.optics[material as usize];
        let skip = self.options.skip_unneeded;
        let reflects = !skip || (self.needs.reflection && (optic.ks.is_some() || optic.fresnel));
        let refracts = !skip || (self.needs.refraction && optic.transmit > 0.0);
        if !reflects && !refracts {
            return local;
        }
        if depth >= self.options.max_depth {
            c.cut_by_depth += 1;
            return local;
        }
        // Weights: reflection (a spectrum), refraction (a scalar), and the refracted ray.
        let (eta_i, eta_t) = if info.entering {
            (1.0, optic.ni)
        } else {
            (optic.ni, 1.0)
        };
        let cos_i = (-d.dot(ns)).clamp(0.0, 1.0);
        let f = if optic.fresnel {
            fresnel_dielectric(cos_i, eta_i, eta_t) as f32
        } else {
            0.0
        };
        let mut wr = match optic.ks {
            Some(ks) => ks,
            None if optic.fresnel => Spectrum::splat(samples, f),
            None => Spectrum::zero(samples),
        };
        let mut wt = if optic.fresnel {
            (1.0 - f) * optic.transmit
        } else {
            optic.transmit
        };
        let mut t_dir = None;
        if refracts {
            let eta = eta_i / eta_t;
            // A shading normal may bend the refracted ray back to the side it came from:
            // refract about the surface's own normal then.
            let through = |t: &DVec3| t.dot(facing) < 0.0;
            t_dir = refract(d, ns, eta)
                .filter(through)
                .or_else(|| refract(d, facing, eta).filter(through));
            if t_dir.is_none() {
                if optic.transmit > 0.0 {
                    c.total_internal += 1;
                }
                wr = wr + Spectrum::splat(samples, wt);
                wt = 0.0;
            }
        }
        let mut out = local;
        let wr_max = wr.samples().iter().fold(0.0f32, |a, &b| a.max(b));
        if reflects || wr_max > 0.0 {
            let child = weight * wr_max;
            if child > 0.0 && child >= self.options.min_weight || !skip {
                let mut r = reflect(d, ns);
                if r.dot(facing) <= 0.0 {
                    r = reflect(d, facing);
                }
                c.reflection += 1;
                let o = sp.spawn_origin(r);
                let l = self.trace(ctx, o, r, depth + 1, child, info.triangle, c);
                out = out.mul_add_to(&wr, &l);
            } else if child > 0.0 {
                c.cut_by_weight += 1;
            }
        }
        if let Some(t) = t_dir {
            let child = weight * wt;
            if child > 0.0 && child >= self.options.min_weight || !skip {
                c.refraction += 1;
                let o = sp.spawn_origin(t);
                let l = self.trace(ctx, o, t, depth + 1, child, info.triangle, c);
                out = out.add_scaled(&l, wt);
            } else if child > 0.0 {
                c.cut_by_weight += 1;
            }
        }
        out
    }
}

/// A hit, ready to shade.
#[derive(Debug, Clone, Copy)]
struct HitInfo {
    triangle: u32,
    sp: SurfacePoint,
    /// Unit direction of the ray that found it.
    d: DVec3,
    /// The ray meets the front (by the triangle's winding).
    entering: bool,
    /// The geometric normal on the ray's side.
    facing: DVec3,
    /// The shading normal on the ray's side.
    ns: DVec3,
    material: u32,
}

/// Per band: the leaf lists and hits of the current tile and block, reused.
#[derive(Debug, Default)]
struct Scratch {
    tile: LeafList,
    block: LeafList,
    hits: Vec<Option<HitInfo>>,
    pixels: Vec<(u32, u32, u32)>,
    blocks: Vec<(std::ops::Range<usize>, std::ops::Range<usize>)>,
    tile_shadows: Vec<Option<LeafList>>,
    origins: Vec<DVec3>,
    shadows: Vec<Option<LeafList>>,
    spare: Vec<LeafList>,
}

/// Unit direction from `point` to `light` and the distance, computed as the model does (so
/// a shadow bundle holds exactly the rays the model asks for).
#[inline]
fn light_towards(light: &SpectralLight, point: DVec3) -> (DVec3, f64) {
    match light {
        SpectralLight::Point { position, .. } => {
            let v = *position - point;
            let d = v.length();
            (v * (1.0 / d), d)
        }
        SpectralLight::Directional { to_light, .. } => (*to_light, f64::INFINITY),
    }
}

/// The frustum of every ray through the areas of pixels `x0..=x1` x `y0..=y1` (for
/// jittered samples), widened by 1e-3 pixel.
fn area_frustum(view: &View<'_>, x0: u32, y0: u32, x1: u32, y1: u32) -> Frustum {
    const M: f64 = 1e-3;
    let (xa, xb) = (f64::from(x0) - M, f64::from(x1) + 1.0 + M);
    let (ya, yb) = (f64::from(y0) - M, f64::from(y1) + 1.0 + M);
    Frustum::from_corner_rays([
        view.ray_through(xa, ya),
        view.ray_through(xb, ya),
        view.ray_through(xb, yb),
        view.ray_through(xa, yb),
    ])
}
