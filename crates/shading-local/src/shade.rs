//! Flat, Gouraud and Phong shading of any visible set, so every hidden-surface method is
//! shaded the same way.
//!
//! Flat (Bouknight 1970): the model once per face, at its centroid, with its face normal.
//! Gouraud (1971): the model at every corner of a face, with that corner's normal, and the
//! intensities interpolated. Phong (1975): the corner normals interpolated, renormalised, and
//! the model evaluated at every pixel centre.
//!
//! Interpolation in screen space is the seed's scanline rule: along the edges of the face's
//! polygon (its corners projected) that cross the pixel's scanline, then along the span
//! between the crossings nearest left and right of the pixel centre ([`scanline_interpolate`]:
//! over a triangle linear in the image; over a polygon of more corners it depends on how the
//! polygon lies in the image, the seed's known weakness). [`Interpolation::Screen`] computes
//! it incrementally, as Gouraud 1971 and Phong 1975 do: per band of [`STEP_BAND`] rows, each
//! face met is walked scanline by scanline; each edge crossing the scanline has its x and its
//! value (colour, or normal) stepped down from the row above by a constant increment per
//! scanline (on its first row in the band, the closed form), and along each span between two
//! consecutive crossings the first pixel centre is the closed form and every further one one
//! constant increment more (over a triangle the increment is the triangle's own, the same on
//! every scanline). An outline monotone in y (every triangle, every convex polygon) is walked
//! by its two edge chains from the top corner, one current edge each; any other (concave,
//! star-shaped) by all its edges with the crossings sorted per scanline. A walk writes only
//! the pixels whose visible triangle is one of its face's; the pixels it misses (a centre
//! that the rasterizer's snapping and tie rules gave the face outside its float crossings;
//! faces that do not project) are the closed form. Counters: `edge_steps` (crossings found
//! by one increment down their edge) and `span_steps` (pixels by one increment along their
//! span). The result is within (k + j + 16) u 2V of the closed form at a span's k-th pixel
//! and an edge's j-th step (u = 2^-24, V the largest value; derived in the test),
//! [`Interpolation::ScreenClosed`] is the closed form at every pixel (the reference), and
//! [`Interpolation::Perspective`] is perspective-correct over the triangles of the shared
//! triangulation.
//!
//! Polygons, ties and degenerate input: a face is interpolated over its own corners, whether
//! or not they are coplanar (a non-planar face's outline is its corners' projection, the
//! outline the seed scan-converts; the point shaded is on the triangle of the shared
//! triangulation under the centre). Crossings are inclusive at both ends of an edge (a
//! scanline through a corner meets both its edges there, at one x); horizontal edges cross
//! nothing; a span of zero width (a sliver, a corner) is skipped and its pixels, if any, are
//! the closed form's. Faces that cross the plane of the eye (in a perspective view) have
//! corners with no projection: they are interpolated perspective-correctly whatever the
//! option, on all their triangles alike; a face clipped only by the sides or the far plane is
//! interpolated on its unclipped outline (only the rows and columns inside the image are
//! walked), which is what the clipped polygon's interpolated corners would give. The shaded
//! point of a pixel is the exact point of its face under the pixel centre (the intersection
//! of the centre ray with the triangle's plane, in f64), never an interpolated depth; so Phong
//! shading with face normals is the model evaluated exactly at every visible point. Faces are
//! two-sided: a face seen from behind ([`View::facing`]) is shaded with its normals turned
//! toward the eye.
//!
//! Cost: O(visible faces or corners) model evaluations for flat and Gouraud, O(pixels) for
//! Phong; the incremental walk O(rows + pixels) per face and band, with O(1) work per
//! scanline for a monotone outline (O(e log e) for e crossings otherwise); in parallel over
//! bands, and the result does not depend on the thread count.

use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{
    BACKGROUND, Buffer, CornerNormals, NormalSource, NormalWeighting, Report, ScreenPlane, Side,
    View, VisibleSet, face_normals,
};

use crate::model::{LocalModel, ModelOptions, TermCounts};
use crate::spectrum::{SampleCountError, SpectralBasis};

/// Which shading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shading {
    /// One evaluation per face.
    #[default]
    Flat,
    /// Intensities at the corners, interpolated.
    Gouraud,
    /// Normals interpolated, the model per pixel.
    Phong,
}

/// How attributes are interpolated across a face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Linearly in the image, over polygons by scanlines (the seed's), incrementally: each
    /// face's edge crossings stepped down its edges by a constant increment per scanline,
    /// and along each span the value at its first pixel, then one constant increment per
    /// pixel.
    #[default]
    Screen,
    /// The same interpolation with every pixel by its closed form (the reference the
    /// incremental spans are tested and timed against).
    ScreenClosed,
    /// Perspective-correct, over the triangles of the shared triangulation.
    Perspective,
}

/// Everything that decides a shaded image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadeOptions {
    /// Flat, Gouraud or Phong.
    pub shading: Shading,
    /// Where the normals of Gouraud and Phong shading come from (flat shading always uses
    /// face normals).
    pub normals: NormalSource,
    /// Crease angle in degrees for vertex normals: faces meeting at a larger angle keep a
    /// hard edge.
    pub crease: Option<f64>,
    /// Screen-space or perspective-correct interpolation.
    pub interpolation: Interpolation,
    /// Wavelength samples, 3 (RGB) to 9.
    pub samples: usize,
    /// The model's options.
    pub model: ModelOptions,
}

impl Default for ShadeOptions {
    fn default() -> Self {
        Self {
            shading: Shading::Flat,
            normals: NormalSource::Vertex(NormalWeighting::Angle),
            crease: None,
            interpolation: Interpolation::Screen,
            samples: 3,
            model: ModelOptions::default(),
        }
    }
}

/// A shaded image and its counters.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaded {
    /// Linear RGB per pixel (black where BACKGROUND), not clamped.
    pub image: Buffer<[f32; 3]>,
    /// Counters: pixels, model evaluations, terms.
    pub report: Report,
}

/// The shading of one scene, prepared once (model, normals) for any number of views.
#[derive(Debug, Clone)]
pub struct Shader {
    model: LocalModel,
    normals: CornerNormals,
    face_normals: Vec<DVec3>,
    options: ShadeOptions,
}

/// Per visible triangle, what every pixel of it needs.
#[derive(Debug, Clone, Copy)]
struct Tri {
    material: u32,
    nearness: ScreenPlane,
    // Perspective-correct barycentrics b1, b2 as affine functions of the view-space point.
    g1: DVec3,
    h1: f64,
    g2: DVec3,
    h2: f64,
    // Screen-space barycentrics b1, b2 as affine functions of the pixel position, when the
    // triangle lies in front of the eye.
    screen: Option<[ScreenPlane; 2]>,
    // Corner normals (turned toward the eye) and, for Gouraud, corner colours.
    normals: [Vec3; 3],
    colours: [Vec3; 3],
    // The face has more than three vertices and is interpolated by scanlines.
    polygon: Option<u32>,
    // Set when the triangle has no usable plane: the point to shade instead.
    edge_on: Option<DVec3>,
}

impl Shader {
    /// Prepares the shading of `scene`.
    ///
    /// # Errors
    /// [`SampleCountError`] when `options.samples` is outside 3 to 9.
    pub fn new(
        scene: &raster_core::Scene,
        options: ShadeOptions,
    ) -> Result<Self, SampleCountError> {
        let basis = SpectralBasis::new(options.samples)?;
        let source = match options.shading {
            Shading::Flat => NormalSource::Face,
            _ => options.normals,
        };
        Ok(Self {
            model: LocalModel::new(scene, basis, options.model),
            normals: CornerNormals::compute(scene, source, options.crease),
            face_normals: face_normals(scene),
            options,
        })
    }

    /// The same shading with another model (one light's part of it, for shadows).
    pub(crate) fn with_model(&self, model: LocalModel) -> Self {
        Self {
            model,
            ..self.clone()
        }
    }

    /// The model.
    #[must_use]
    pub fn model(&self) -> &LocalModel {
        &self.model
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &ShadeOptions {
        &self.options
    }

    /// Shades `visible`, a visible set of `view` from any method. Uses the triangle ids the
    /// method provided, or finds them ([`VisibleSet::attach_surface`]). Everything is
    /// evaluated in view space (the model's lights moved there once: [`LocalModel::in_view`]).
    ///
    /// # Panics
    /// When `visible` is not the size of `view`.
    #[must_use]
    pub fn shade(&self, view: &View<'_>, visible: &VisibleSet) -> Shaded {
        assert_eq!(
            (visible.width(), visible.height()),
            (view.width(), view.height()),
            "visible set and view of different sizes"
        );
        self.shade_rows(view, 0, visible)
    }

    /// Shades a band of `view`: `visible` is rows `y0..y0 + visible.height()` of the view's
    /// visible set (row 0 of it is image row `y0`), as the scanline z-buffer hands its bands
    /// out, with `y0` a multiple of [`STEP_BAND`] (where the whole frame's incremental walks
    /// start afresh). Each pixel gets exactly the value [`Shader::shade`] gives it in the
    /// whole frame (a walk steps only down from its band's first row), so an image shaded
    /// band by band equals the whole-frame image bit for bit; the counters are the band's (a
    /// flat face seen in several bands is evaluated in each).
    ///
    /// # Panics
    /// When the band does not lie in `view` (another width, or rows below its last), or
    /// `y0` is not a multiple of [`STEP_BAND`].
    #[must_use]
    pub fn shade_rows(&self, view: &View<'_>, y0: u32, visible: &VisibleSet) -> Shaded {
        assert!(
            visible.width() == view.width()
                && u64::from(y0) + u64::from(visible.height()) <= u64::from(view.height()),
            "band outside the view"
        );
        assert!(
            y0.is_multiple_of(STEP_BAND),
            "a band starts at a multiple of STEP_BAND rows, not at row {y0}"
        );
        let owned;
        let vis = if self.options.shading == Shading::Flat || visible.triangles().is_some() {
            visible
        } else {
            let mut v = visible.clone();
            v.attach_surface_rows(view, y0);
            owned = v;
            &owned
        };
        let model = self.model.in_view(view.camera());
        let (w, h) = (vis.width(), vis.height());
        let scene = view.scene();
        let mut image = Buffer::new(w, h, [0.0f32; 3]);
        let band = (BAND * w) as usize;
        // Pixels of Gouraud and Phong shading found by one increment along their span, and
        // edge crossings found by one increment down their edge.
        let mut span_steps = 0u64;
        let mut edge_steps = 0u64;
        let (pixels, counts) = match self.options.shading {
            Shading::Flat => {
                // One evaluation per visible face.
                let faces = marked(scene.face_count(), vis.ids().as_slice());
                let colours: Vec<(Vec3, TermCounts)> = faces
                    .par_iter()
                    .map(|&f| {
                        let vp = view.view_positions();
                        let verts = scene.face_vertices(f);
                        let c = verts.iter().map(|&i| vp[i as usize]).sum::<DVec3>()
                            / verts.len() as f64;
                        let n = view.camera().dir_to_view(self.face_normals[f as usize]);
                        let n = if view.face_facing(f) == Side::Back {
                            -n
                        } else {
                            n
                        };
                        let mut tc = TermCounts::default();
                        let m = scene.faces()[f as usize].material;
                        let rgb = model.evaluate_rgb(m, c, n, to_eye(view, c), &mut tc);
                        (rgb, tc)
                    })
                    .collect();
                let mut colour = vec![[0.0f32; 3]; scene.face_count()];
                let mut counts = TermCounts::default();
                for (&f, (c, tc)) in faces.iter().zip(&colours) {
                    colour[f as usize] = c.to_array();
                    counts.add(tc);
                }
                let ids = vis.ids().as_slice();
                let pixels = image
                    .as_mut_slice()
                    .par_chunks_mut(band)
                    .enumerate()
                    .map(|(b, out)| {
                        let mut n = 0u64;
                        for (i, px) in out.iter_mut().enumerate() {
                            let id = ids[b * band + i];
                            if id != BACKGROUND {
                                *px = colour[id as usize];
                                n += 1;
                            }
                        }
                        n
                    })
                    .sum();
                (pixels, counts)
            }
            Shading::Gouraud | Shading::Phong => {
                let tris_buf = vis.triangles().expect("attached above");
                let (slot, tris, outlines, mut counts) = self.prepare(view, &model, tris_buf);
                // Pixel rays without divisions: the view-space direction (or origin, for
                // an orthographic view) is affine in the pixel position.
                // (Of the whole view: a band is only some of its rows.)
                let (vw, vh) = (f64::from(view.width()), f64::from(view.height()));
                let (hx, hy) = view.camera().half_extent(vw / vh);
                let pass = Pass {
                    view,
                    model: &model,
                    slot: &slot,
                    tris: &tris,
                    outlines: &outlines,
                    tri_ids: tris_buf.as_slice(),
                    width: w,
                    hx,
                    hy,
                    ax: 2.0 * hx / vw,
                    ay: -2.0 * hy / vh,
                    row0: y0,
                    persp: view.camera().is_perspective(),
                    phong: self.options.shading == Shading::Phong,
                    incremental: self.options.interpolation == Interpolation::Screen,
                };
                let rows = (STEP_BAND * w) as usize;
                let sum = image
                    .as_mut_slice()
                    .par_chunks_mut(rows)
                    .enumerate()
                    .map_init(
                        || BandScratch::new(outlines.count()),
                        |scratch, (b, out)| pass.band(y0 + b as u32 * STEP_BAND, out, scratch),
                    )
                    .reduce(PassCounts::default, PassCounts::sum);
                counts.add(&sum.terms);
                span_steps = sum.span_steps;
                edge_steps = sum.edge_steps;
                (sum.pixels, counts)
            }
        };
        let mut report = Report::default();
        report.add("pixels", pixels);
        report.add("model_evaluations", counts.evaluations);
        report.add("diffuse_terms", counts.diffuse);
        report.add("specular_terms", counts.specular);
        report.add("unlit_light_samples", counts.unlit);
        report.add("lights", self.model.lights().len() as u64);
        report.add(
            "specular_evaluated",
            u64::from(self.model.needs().specular || !self.options.model.skip_unneeded),
        );
        report.add("samples", self.model.basis().samples() as u64);
        report.add("span_steps", span_steps);
        report.add("edge_steps", edge_steps);
        Shaded { image, report }
    }

    /// Transparency (the seed's use of the O-buffer): the layers of surfaces along every
    /// pixel ray, nearest first (`layers[k]` holds each pixel's `k`-th surface), each shaded
    /// and composited front to back by its material's opacity `d` (MTL `d`, 1 - `Tr`):
    /// `C = sum_k T_k d_k C_k`, `T_0 = 1`, `T_{k+1} = T_k (1 - d_k)`. A pixel is done at
    /// its first opaque surface; layers past every pixel's are not shaded.
    ///
    /// # Panics
    /// When a layer is not the size of `view`.
    #[must_use]
    pub fn shade_layers(&self, view: &View<'_>, layers: &[VisibleSet]) -> Shaded {
        self.composite_layers(view, layers, |layer| self.shade(view, layer))
    }

    /// [`Shader::shade_layers`] with each layer shaded by `shade` (shadows hook in here).
    pub(crate) fn composite_layers(
        &self,
        view: &View<'_>,
        layers: &[VisibleSet],
        shade: impl Fn(&VisibleSet) -> Shaded,
    ) -> Shaded {
        let Some(first) = layers.first() else {
            let (w, h) = (view.width(), view.height());
            return Shaded {
                image: Buffer::new(w, h, [0.0; 3]),
                report: Report::default(),
            };
        };
        let (w, h) = (first.width(), first.height());
        let scene = view.scene();
        let mut image = vec![Vec3::ZERO; (w * h) as usize];
        let mut transmit = vec![1.0f32; (w * h) as usize];
        let mut report = Report::default();
        let mut shaded_layers = 0u64;
        for layer in layers {
            let ids = layer.ids().as_slice();
            if !ids
                .iter()
                .zip(&transmit)
                .any(|(&id, &t)| id != BACKGROUND && t > 0.0)
            {
                break;
            }
            shaded_layers += 1;
            let s = shade(layer);
            for (p, &id) in ids.iter().enumerate() {
                if id == BACKGROUND || transmit[p] == 0.0 {
                    continue;
                }
                let d = scene.face_material(id).dissolve.clamp(0.0, 1.0);
                image[p] += Vec3::from(s.image.as_slice()[p]) * (transmit[p] * d);
                transmit[p] *= 1.0 - d;
            }
            if shaded_layers == 1 {
                report = s.report;
            }
        }
        report.add("layers_shaded", shaded_layers);
        Shaded {
            image: Buffer::from_vec(w, h, image.iter().map(Vec3::to_array).collect())
                .expect("size"),
            report,
        }
    }

    /// Per visible triangle (and polygon face) the data its pixels need, in view space;
    /// Gouraud's corner colours are evaluated here.
    fn prepare(
        &self,
        view: &View<'_>,
        model: &LocalModel,
        tris_buf: &Buffer<u32>,
    ) -> (Vec<u32>, Vec<Tri>, Outlines, TermCounts) {
        let scene = view.scene();
        let list = marked(scene.triangles().len(), tris_buf.as_slice());
        let mut slot = vec![u32::MAX; scene.triangles().len()];
        for (i, &t) in list.iter().enumerate() {
            slot[t as usize] = i as u32;
        }
        let gouraud = self.options.shading == Shading::Gouraud;
        let screen = matches!(
            self.options.interpolation,
            Interpolation::Screen | Interpolation::ScreenClosed
        );
        let vp = view.view_positions();
        // A vertex projects when it lies in front of the eye (any vertex does in an
        // orthographic view); a face is interpolated in screen space only when all of its
        // vertices do, and then on every one of its triangles alike.
        let persp = view.camera().is_perspective();
        let in_front = |i: u32| !persp || -vp[i as usize].z > 0.0;
        let projects = |f: u32| scene.face_vertices(f).iter().all(|&i| in_front(i));
        let tf = scene.triangle_faces();
        // The faces of the visible triangles, in order.
        let mut faces: Vec<u32> = list.iter().map(|&t| tf[t as usize]).collect();
        faces.dedup();
        // A face seen from behind has its normals turned toward the eye.
        let corner_value =
            |f: u32, back: bool, corner: u32, vertex: u32, tc: &mut TermCounts| -> (Vec3, Vec3) {
                let mut n = view
                    .camera()
                    .dir_to_view(self.normals.as_slice()[corner as usize].as_dvec3());
                if back {
                    n = -n;
                }
                let c = if gouraud {
                    let p = vp[vertex as usize];
                    let m = scene.faces()[f as usize].material;
                    model.evaluate_rgb(m, p, n.normalize_or_zero(), to_eye(view, p), tc)
                } else {
                    Vec3::ZERO
                };
                (n.as_vec3(), c)
            };
        // The faces interpolated by scanlines over their outline, once each: under
        // incremental screen interpolation every face that projects (its edges are
        // stepped), under the closed form those of more than three vertices (triangles
        // keep their screen barycentrics).
        let incremental = self.options.interpolation == Interpolation::Screen;
        let poly_faces: Vec<u32> = if screen {
            faces
                .iter()
                .copied()
                .filter(|&f| (incremental || scene.face_vertices(f).len() > 3) && projects(f))
                .collect()
        } else {
            Vec::new()
        };
        // Their corners (and, when incremental, edge increments and heads) in flat arrays,
        // filled in parallel by chunks of faces, each chunk its own slices (no allocation
        // per face, no copy).
        let mut start = Vec::with_capacity(poly_faces.len() + 1);
        start.push(0u32);
        for &f in &poly_faces {
            start.push(start[start.len() - 1] + scene.face_vertices(f).len() as u32);
        }
        let total = start[start.len() - 1] as usize;
        let mut screen_pts = vec![DVec2::ZERO; total];
        let mut values = vec![[0.0f32; 3]; total];
        let mut steps = vec![Step::default(); if incremental { total } else { 0 }];
        let mut heads = vec![Head::default(); if incremental { poly_faces.len() } else { 0 }];
        const CHUNK: usize = 1024;
        let mut jobs = Vec::new();
        {
            let (mut sc, mut va, mut st, mut hd) = (
                &mut screen_pts[..],
                &mut values[..],
                &mut steps[..],
                &mut heads[..],
            );
            for (ci, chunk) in poly_faces.chunks(CHUNK).enumerate() {
                let f0 = ci * CHUNK;
                let n = (start[f0 + chunk.len()] - start[f0]) as usize;
                let (ns, nh) = if incremental {
                    (n, chunk.len())
                } else {
                    (0, 0)
                };
                let (a, r) = std::mem::take(&mut sc).split_at_mut(n);
                sc = r;
                let (b, r) = std::mem::take(&mut va).split_at_mut(n);
                va = r;
                let (c, r) = std::mem::take(&mut st).split_at_mut(ns);
                st = r;
                let (d, r) = std::mem::take(&mut hd).split_at_mut(nh);
                hd = r;
                jobs.push((f0, chunk, a, b, c, d));
            }
        }
        let mut counts = jobs
            .into_par_iter()
            .map(|(f0, chunk, sc, va, st, hd)| {
                let mut tc = TermCounts::default();
                let c0 = start[f0] as usize;
                for (i, &f) in chunk.iter().enumerate() {
                    let face = &scene.faces()[f as usize];
                    let back = view.face_facing(f) == Side::Back;
                    let verts = scene.face_vertices(f);
                    let o = start[f0 + i] as usize - c0;
                    let len = verts.len();
                    for (k, &v) in verts.iter().enumerate() {
                        let (n, c) = corner_value(f, back, face.start + k as u32, v, &mut tc);
                        sc[o + k] = view.project(vp[v as usize]);
                        va[o + k] = if gouraud { c } else { n }.to_array();
                    }
                    if !incremental {
                        continue;
                    }
                    let (mut ymin, mut ymax, mut top) = (f64::INFINITY, f64::NEG_INFINITY, 0);
                    // Monotone in y when the edges' directions in y (horizontal ones aside)
                    // change sign twice round the outline.
                    let (mut turns, mut prev, mut first_dir) = (0, 0, 0);
                    for k in 0..len {
                        let (a, b) = (o + k, o + (k + 1) % len);
                        st[a] = Step::new(sc[a], sc[b], Vec3::from(va[a]), Vec3::from(va[b]));
                        if sc[a].y < ymin {
                            (ymin, top) = (sc[a].y, k);
                        }
                        ymax = ymax.max(sc[a].y);
                        let d = sc[b].y - sc[a].y;
                        let d = if d > 0.0 {
                            1
                        } else if d < 0.0 {
                            -1
                        } else {
                            continue;
                        };
                        turns += i32::from(prev != 0 && d != prev);
                        if first_dir == 0 {
                            first_dir = d;
                        }
                        prev = d;
                    }
                    turns += i32::from(prev != first_dir);
                    let t0 = tf.partition_point(|&g| g < f);
                    let t1 = tf.partition_point(|&g| g <= f);
                    // A triangle's gradient along x: with e1 = s1 - s0, e2 = s2 - s0 and
                    // d = e1 x e2, dv/dx = ((v1 - v0) e2.y - (v2 - v0) e1.y) / d.
                    let (e1, e2, d) = if len == 3 {
                        let (e1, e2) = (sc[o + 1] - sc[o], sc[o + 2] - sc[o]);
                        (e1, e2, e1.perp_dot(e2))
                    } else {
                        (DVec2::ZERO, DVec2::ZERO, 0.0)
                    };
                    let linear = d != 0.0 && d.is_finite();
                    let dvdx = if linear {
                        let v = |j: usize| Vec3::from(va[o + j]).as_dvec3();
                        ((v(1) - v(0)) * e2.y - (v(2) - v(0)) * e1.y) / d
                    } else {
                        DVec3::ZERO
                    };
                    hd[i] = Head {
                        ymin,
                        ymax,
                        t0: t0 as u32,
                        nt: (t1 - t0) as u32,
                        top: if turns == 2 { top as u32 } else { NO_OUTLINE },
                        linear,
                        dvdx: dvdx.as_vec3(),
                    };
                }
                tc
            })
            .reduce(TermCounts::default, |mut a, b| {
                a.add(&b);
                a
            });
        let mut key = Vec::new();
        if incremental {
            key = vec![NO_OUTLINE; tf.len()];
            for (i, h) in heads.iter().enumerate() {
                key[h.t0 as usize..(h.t0 + h.nt) as usize].fill(i as u32);
            }
        }
        let outlines = Outlines {
            start,
            screen: screen_pts,
            values,
            steps,
            heads,
            key,
        };
        let tris: Vec<(Tri, TermCounts)> = list
            .par_iter()
            .map(|&t| {
                let f = tf[t as usize];
                let v = view.triangle(t);
                let idx = scene.triangles()[t as usize];
                let corners = scene.triangle_corners()[t as usize];
                let mut tc = TermCounts::default();
                let polygon = if incremental {
                    let k = outlines.key[t as usize];
                    (k != NO_OUTLINE).then_some(k)
                } else {
                    poly_faces.binary_search(&f).ok().map(|i| i as u32)
                };
                if gouraud && incremental && polygon.is_some() {
                    // Gouraud over an outline needs nothing else of the triangle.
                    return (
                        Tri::of_outline(scene.faces()[f as usize].material, polygon),
                        tc,
                    );
                }
                let mut normals = [Vec3::ZERO; 3];
                let mut colours = [Vec3::ZERO; 3];
                if polygon.is_none() {
                    let back = view.face_facing(f) == Side::Back;
                    for k in 0..3 {
                        (normals[k], colours[k]) =
                            corner_value(f, back, corners[k], idx[k], &mut tc);
                    }
                }
                let n = (v[1] - v[0]).cross(v[2] - v[0]);
                let area2 = n.length_squared();
                let (g1, g2) = if area2 > 0.0 && area2.is_finite() {
                    ((v[2] - v[0]).cross(n) / area2, n.cross(v[1] - v[0]) / area2)
                } else {
                    (DVec3::ZERO, DVec3::ZERO)
                };
                let degenerate = area2 == 0.0 || !area2.is_finite();
                // (A triangle of an outline is interpolated over the outline.)
                let screen_planes = (screen && polygon.is_none() && projects(f) && !degenerate)
                    .then(|| {
                        let s = v.map(|p| view.project(p));
                        // The screen barycentrics as planes over the image: with e1 = s1 - s0,
                        // e2 = s2 - s0 and d = e1 x e2, b1 = ((q - s0) x e2) / d and
                        // b2 = (e1 x (q - s0)) / d.
                        let (e1, e2) = (s[1] - s[0], s[2] - s[0]);
                        let d = e1.perp_dot(e2);
                        (d != 0.0 && d.is_finite()).then_some([
                            ScreenPlane {
                                a: e2.y / d,
                                b: -e2.x / d,
                                c: (-s[0].x * e2.y + s[0].y * e2.x) / d,
                            },
                            ScreenPlane {
                                a: -e1.y / d,
                                b: e1.x / d,
                                c: (-e1.x * s[0].y + e1.y * s[0].x) / d,
                            },
                        ])
                    })
                    .flatten();
                let plane = view.nearness_plane(v);
                (
                    Tri {
                        material: scene.faces()[f as usize].material,
                        nearness: plane.unwrap_or(ScreenPlane {
                            a: 0.0,
                            b: 0.0,
                            c: 0.0,
                        }),
                        // Edge-on or degenerate: no plane to intersect; its pixels (only
                        // ever a tie) are shaded at its first vertex.
                        edge_on: (plane.is_none() || degenerate).then_some(v[0]),
                        g1,
                        h1: -v[0].dot(g1),
                        g2,
                        h2: -v[0].dot(g2),
                        screen: screen_planes,
                        normals,
                        colours,
                        polygon,
                    },
                    tc,
                )
            })
            .collect();
        let tris = tris
            .into_iter()
            .map(|(t, tc)| {
                counts.add(&tc);
                t
            })
            .collect();
        (slot, tris, outlines, counts)
    }
}

/// Rows per band of the Gouraud and Phong pass: each band starts its edges afresh (by the
/// closed form at its first row), so a face's edges are stepped at most `STEP_BAND - 1`
/// times in a row, and the image does not depend on the thread count.
pub const STEP_BAND: u32 = 32;

/// The outlines of the faces interpolated by scanlines, in flat arrays: outline `i` has
/// the corners `start[i]..start[i + 1]`, in the face's order, and as many edges (corner
/// `j` to the next), each corner with its projection and the value interpolated (Gouraud's
/// colour, Phong's normal).
#[derive(Debug, Clone, Default)]
struct Outlines {
    start: Vec<u32>,
    screen: Vec<DVec2>,
    values: Vec<[f32; 3]>,
    // Incremental screen interpolation only: per corner the increments of the edge from
    // it to the next corner, per outline its extent and triangles, per scene triangle its
    // outline ([`NO_OUTLINE`] for none).
    steps: Vec<Step>,
    heads: Vec<Head>,
    key: Vec<u32>,
}

impl Tri {
    /// A triangle known only by its material and its outline.
    fn of_outline(material: u32, polygon: Option<u32>) -> Self {
        let zero = ScreenPlane {
            a: 0.0,
            b: 0.0,
            c: 0.0,
        };
        Self {
            material,
            nearness: zero,
            g1: DVec3::ZERO,
            h1: 0.0,
            g2: DVec3::ZERO,
            h2: 0.0,
            screen: None,
            normals: [Vec3::ZERO; 3],
            colours: [Vec3::ZERO; 3],
            polygon,
            edge_on: None,
        }
    }
}

/// No outline: a triangle whose face is not interpolated by scanlines.
const NO_OUTLINE: u32 = u32::MAX;

impl Outlines {
    fn count(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
    fn range(&self, i: u32) -> std::ops::Range<usize> {
        self.start[i as usize] as usize..self.start[i as usize + 1] as usize
    }
    /// Edge `k` of the outline whose corners are `r` (corner `k` to the next).
    #[inline]
    fn edge(&self, r: &std::ops::Range<usize>, k: usize) -> Edge {
        let (a, b) = (
            r.start + k,
            if r.start + k + 1 == r.end {
                r.start
            } else {
                r.start + k + 1
            },
        );
        Edge {
            a: self.screen[a],
            b: self.screen[b],
            va: Vec3::from(self.values[a]),
            vb: Vec3::from(self.values[b]),
            step: self.steps[a],
        }
    }
}

/// Per outline: its extent in y, its triangles (the first id and the count: a face's
/// triangles are consecutive), and its top corner where it is monotone in y
/// ([`NO_OUTLINE`] where it is not).
#[derive(Debug, Clone, Copy, Default)]
struct Head {
    ymin: f64,
    ymax: f64,
    t0: u32,
    nt: u32,
    top: u32,
    // A triangle: the value's increment per pixel along x, the same on every scanline
    // (interpolation over a triangle is linear in the image).
    linear: bool,
    dvdx: Vec3,
}

/// The increments of an edge from one scanline to the next: of the crossing's x, and of
/// its value.
#[derive(Debug, Clone, Copy, Default)]
struct Step {
    dxdy: f64,
    dvdy: Vec3,
}

impl Step {
    fn new(a: DVec2, b: DVec2, va: Vec3, vb: Vec3) -> Self {
        let dy = b.y - a.y;
        Self {
            dxdy: (b.x - a.x) / dy,
            dvdy: (vb - va) * (1.0 / dy) as f32,
        }
    }
}

/// One polygon edge from corner `a` to corner `b` (pixel coordinates), with the values
/// there and its increments: its crossing of the scanline through `y` is `a.x + (b.x -
/// a.x) t` with value `va + (vb - va) t`, `t = (y - a.y) / (b.y - a.y)` (the closed form,
/// exactly what [`scanline_interpolate`] computes), and one scanline further down
/// `step.dxdy` and `step.dvdy` more.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: DVec2,
    b: DVec2,
    va: Vec3,
    vb: Vec3,
    step: Step,
}

impl Edge {
    /// The edge crosses the scanline through `yc` (ends included; never a horizontal edge).
    #[inline]
    fn crosses(&self, yc: f64) -> bool {
        self.a.y != self.b.y && yc >= self.a.y.min(self.b.y) && yc <= self.a.y.max(self.b.y)
    }
    /// The crossing with the scanline through `yc` and its value, by the closed form.
    #[inline]
    fn at(&self, yc: f64) -> (f64, Vec3) {
        let t = (yc - self.a.y) / (self.b.y - self.a.y);
        (
            self.a.x + (self.b.x - self.a.x) * t,
            self.va + (self.vb - self.va) * t as f32,
        )
    }
}

/// Where an edge's crossing is in the current face walk: the row it was last at
/// (`u32::MAX`: not yet), the crossing's x and value there.
#[derive(Debug, Clone, Copy)]
struct EdgeState {
    row: u32,
    x: f64,
    v: Vec3,
}

/// Per worker, reused from band to band: which outlines the current band has met
/// (`stamp`, the band's first row plus one) in order (`faces`), the edge states of the
/// face being walked, the crossings of one scanline, and which pixels of the band the
/// walks have shaded.
struct BandScratch {
    stamp: Vec<u32>,
    faces: Vec<u32>,
    state: Vec<EdgeState>,
    cross: Vec<(f64, Vec3)>,
    done: Vec<bool>,
}

impl BandScratch {
    fn new(outlines: usize) -> Self {
        Self {
            stamp: vec![0; outlines],
            faces: Vec::new(),
            state: Vec::new(),
            cross: Vec::new(),
            done: Vec::new(),
        }
    }
}

/// What the bands of a pass add up.
#[derive(Debug, Clone, Copy, Default)]
struct PassCounts {
    pixels: u64,
    terms: TermCounts,
    span_steps: u64,
    edge_steps: u64,
}

impl PassCounts {
    fn sum(mut self, o: PassCounts) -> PassCounts {
        self.pixels += o.pixels;
        self.terms.add(&o.terms);
        self.span_steps += o.span_steps;
        self.edge_steps += o.edge_steps;
        self
    }
}

/// Everything the bands of a Gouraud or Phong pass share.
struct Pass<'a> {
    view: &'a View<'a>,
    model: &'a LocalModel,
    slot: &'a [u32],
    tris: &'a [Tri],
    outlines: &'a Outlines,
    tri_ids: &'a [u32],
    width: u32,
    hx: f64,
    hy: f64,
    ax: f64,
    ay: f64,
    persp: bool,
    phong: bool,
    incremental: bool,
    // The image row of `tri_ids`' first row (a band's, under [`Shader::shade_rows`]).
    row0: u32,
}

impl Pass<'_> {
    /// Shades the band of rows from `y0` into `out`: under incremental interpolation each
    /// outline the band meets is walked (scanline by scanline, span by span) and writes its
    /// own pixels; every pixel left (no outline, or a centre outside the float crossings by
    /// the rasterizer's snapping and tie rules) by the closed form; then, for Phong, the
    /// model at every pixel with the interpolated normal there.
    fn band(&self, y0: u32, out: &mut [[f32; 3]], s: &mut BandScratch) -> PassCounts {
        let w = self.width as usize;
        let ids = &self.tri_ids[(y0 - self.row0) as usize * w..][..out.len()];
        let mut c = PassCounts::default();
        s.done.clear();
        s.done.resize(out.len(), false);
        if self.incremental {
            // The outlines of the band's pixels, in order of first appearance.
            let stamp = y0 + 1;
            s.faces.clear();
            let mut last = NO_TRIANGLE;
            for &t in ids {
                if t == last || t == NO_TRIANGLE {
                    continue;
                }
                last = t;
                let k = self.outlines.key[t as usize];
                if k != NO_OUTLINE && s.stamp[k as usize] != stamp {
                    s.stamp[k as usize] = stamp;
                    s.faces.push(k);
                }
            }
            // Walked in outline order, their data in memory order (the image does not
            // depend on the order: each pixel is written by its own face's walk only).
            s.faces.sort_unstable();
            for f in 0..s.faces.len() {
                let k = s.faces[f];
                if self.outlines.heads[k as usize].top == NO_OUTLINE {
                    self.walk(k, y0, ids, out, s, &mut c);
                } else {
                    self.walk_monotone(k, y0, ids, out, s, &mut c);
                }
            }
        }
        for (i, px) in out.iter_mut().enumerate() {
            let t = ids[i];
            if t == NO_TRIANGLE {
                continue;
            }
            c.pixels += 1;
            if !s.done[i] {
                let (x, y) = ((i % w) as u32, y0 + (i / w) as u32);
                *px = self
                    .closed(&self.tris[self.slot[t as usize] as usize], x, y)
                    .to_array();
            }
        }
        if self.phong {
            for (i, px) in out.iter_mut().enumerate() {
                let t = ids[i];
                if t == NO_TRIANGLE {
                    continue;
                }
                let (x, y) = ((i % w) as u32, y0 + (i / w) as u32);
                let td = &self.tris[self.slot[t as usize] as usize];
                let n = Vec3::from(*px).as_dvec3().normalize_or_zero();
                let v = if self.persp {
                    let q = self.ray(x, y);
                    -DVec3::new(q.x, q.y, -1.0).normalize()
                } else {
                    DVec3::Z
                };
                *px = self
                    .model
                    .evaluate_rgb(td.material, self.point(td, x, y), n, v, &mut c.terms)
                    .to_array();
            }
        }
        c
    }

    /// Walks outline `k` over the rows of the band from `y0` (Gouraud 1971's scan
    /// conversion, for any outline): per scanline the crossings of the edges that cross
    /// it, each stepped down from the row above by its constant increment (or, on the
    /// edge's first row in the band, by the closed form), sorted; between each two
    /// consecutive crossings a span ([`Pass::span`]).
    fn walk(
        &self,
        k: u32,
        y0: u32,
        ids: &[u32],
        out: &mut [[f32; 3]],
        s: &mut BandScratch,
        c: &mut PassCounts,
    ) {
        let w = self.width as usize;
        let Some((first, last)) = self.rows(k, y0, (out.len() / w) as u32) else {
            return;
        };
        let r = self.outlines.range(k);
        let head = self.outlines.heads[k as usize];
        s.state.clear();
        s.state.resize(
            r.len(),
            EdgeState {
                row: u32::MAX,
                x: 0.0,
                v: Vec3::ZERO,
            },
        );
        for y in first..=last {
            let yc = f64::from(y) + 0.5;
            s.cross.clear();
            for (j, st) in s.state.iter_mut().enumerate() {
                let e = self.outlines.edge(&r, j);
                if !e.crosses(yc) {
                    continue;
                }
                if st.row != u32::MAX && st.row + 1 == y {
                    // Down the edge, one constant increment per scanline.
                    st.x += e.step.dxdy;
                    st.v += e.step.dvdy;
                    c.edge_steps += 1;
                } else {
                    (st.x, st.v) = e.at(yc);
                }
                st.row = y;
                s.cross.push((st.x, st.v));
            }
            s.cross.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let row = (y - y0) as usize * w;
            for i in 1..s.cross.len() {
                let ((xl, vl), (xr, vr)) = (s.cross[i - 1], s.cross[i]);
                self.span(xl, vl, xr, vr, row, head, ids, out, &mut s.done, c);
            }
        }
    }

    /// The band rows (first, last) whose centre `y + 0.5` lies within outline `k`'s extent.
    #[inline]
    fn rows(&self, k: u32, y0: u32, rows: u32) -> Option<(u32, u32)> {
        let h = &self.outlines.heads[k as usize];
        let first = ceil(h.ymin - 0.5).max(f64::from(y0));
        let last = floor(h.ymax - 0.5).min(f64::from(y0 + rows - 1));
        // (NaN, from an outline at infinity, walks nothing.)
        first
            .partial_cmp(&last)
            .is_some_and(std::cmp::Ordering::is_le)
            .then_some((first as u32, last as u32))
    }

    /// [`Pass::walk`] for an outline that is monotone in y (every triangle; most polygons):
    /// exactly two edges cross each scanline, one of the chain from the top corner forward
    /// and one of the chain from it backward, so each chain keeps one current edge and its
    /// crossing, stepped from row to row, and moves on to the next edge where one ends (the
    /// next edge's first crossing by the closed form).
    fn walk_monotone(
        &self,
        k: u32,
        y0: u32,
        ids: &[u32],
        out: &mut [[f32; 3]],
        s: &mut BandScratch,
        c: &mut PassCounts,
    ) {
        let w = self.width as usize;
        let Some((first, last)) = self.rows(k, y0, (out.len() / w) as u32) else {
            return;
        };
        let r = self.outlines.range(k);
        let n = r.len();
        let head = self.outlines.heads[k as usize];
        let top = head.top as usize;
        // Each chain: its current edge, the row it was last at (none yet), the crossing.
        let mut chains = [
            (
                top,
                self.outlines.edge(&r, top),
                u32::MAX,
                0.0f64,
                Vec3::ZERO,
            ),
            {
                let j = (top + n - 1) % n;
                (j, self.outlines.edge(&r, j), u32::MAX, 0.0, Vec3::ZERO)
            },
        ];
        for y in first..=last {
            let yc = f64::from(y) + 0.5;
            let mut cross = [(0.0f64, Vec3::ZERO); 2];
            let mut found = 0;
            for (ci, ch) in chains.iter_mut().enumerate() {
                // On to the chain's next edge while the current one is horizontal or ends
                // above this scanline (at most once round the outline).
                for _ in 0..n {
                    if ch.1.a.y != ch.1.b.y && yc <= ch.1.a.y.max(ch.1.b.y) {
                        break;
                    }
                    ch.0 = if ci == 0 {
                        (ch.0 + 1) % n
                    } else {
                        (ch.0 + n - 1) % n
                    };
                    ch.1 = self.outlines.edge(&r, ch.0);
                    ch.2 = u32::MAX;
                }
                if !ch.1.crosses(yc) {
                    continue;
                }
                if ch.2 != u32::MAX && ch.2 + 1 == y {
                    // Down the edge, one constant increment per scanline.
                    ch.3 += ch.1.step.dxdy;
                    ch.4 += ch.1.step.dvdy;
                    c.edge_steps += 1;
                } else {
                    (ch.3, ch.4) = ch.1.at(yc);
                }
                ch.2 = y;
                cross[found] = (ch.3, ch.4);
                found += 1;
            }
            if found < 2 {
                continue;
            }
            if cross[1].0 < cross[0].0 {
                cross.swap(0, 1);
            }
            let row = (y - y0) as usize * w;
            let ((xl, vl), (xr, vr)) = (cross[0], cross[1]);
            self.span(xl, vl, xr, vr, row, head, ids, out, &mut s.done, c);
        }
    }

    /// One span of an outline's walk, from crossing `xl` (value `vl`) to `xr` (`vr`) on
    /// the band row starting at `row`: the pixels whose centre lies in `[xl, xr]` within
    /// the image, the first by the closed form and each further one by the span's constant
    /// increment; written where the pixel's triangle is one of the face's.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn span(
        &self,
        xl: f64,
        vl: Vec3,
        xr: f64,
        vr: Vec3,
        row: usize,
        head: Head,
        ids: &[u32],
        out: &mut [[f32; 3]],
        done: &mut [bool],
        c: &mut PassCounts,
    ) {
        if !xr.partial_cmp(&xl).is_some_and(std::cmp::Ordering::is_gt) {
            return;
        }
        let w = self.width as usize;
        let xa = ceil(xl - 0.5).max(0.0);
        let xb = floor(xr - 0.5).min((w - 1) as f64);
        if !xa.partial_cmp(&xb).is_some_and(std::cmp::Ordering::is_le) {
            return;
        }
        let (mut v, step) = if head.linear {
            // A triangle: its one increment, no division per span.
            (vl + head.dvdx * (xa + 0.5 - xl) as f32, head.dvdx)
        } else {
            let t = ((xa + 0.5 - xl) / (xr - xl)) as f32;
            let per = (1.0 / (xr - xl)) as f32;
            (vl + (vr - vl) * t, (vr - vl) * per)
        };
        let (xa, xb) = (xa as usize, xb as usize);
        for x in xa..=xb {
            let i = row + x;
            if ids[i].wrapping_sub(head.t0) < head.nt && !done[i] {
                out[i] = v.to_array();
                done[i] = true;
                c.span_steps += u64::from(x > xa);
            }
            v += step;
        }
    }

    /// The view-space ray through the centre of pixel `(x, y)` at unit depth (its
    /// direction in a perspective view, its origin in an orthographic one).
    #[inline]
    fn ray(&self, x: u32, y: u32) -> DVec2 {
        DVec2::new(
            (f64::from(x) + 0.5) * self.ax - self.hx,
            (f64::from(y) + 0.5) * self.ay + self.hy,
        )
    }

    /// The exact point of `td`'s plane under the centre of pixel `(x, y)`, in view space.
    #[inline]
    fn point(&self, td: &Tri, x: u32, y: u32) -> DVec3 {
        if let Some(v0) = td.edge_on {
            return v0;
        }
        let depth = self.view.nearness_to_depth(td.nearness.at_centre(x, y));
        let q = self.ray(x, y);
        if self.persp {
            DVec3::new(q.x * depth, q.y * depth, -depth)
        } else {
            DVec3::new(q.x, q.y, -depth)
        }
    }

    /// The interpolated value (Gouraud's colour, Phong's normal) at pixel `(x, y)` of `td`
    /// by the closed form: over an outline by [`scanline_interpolate`], over a triangle by
    /// its screen barycentrics, or perspective-correct.
    fn closed(&self, td: &Tri, x: u32, y: u32) -> Vec3 {
        if let Some(i) = td.polygon {
            let r = self.outlines.range(i);
            let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            return Vec3::from(scanline_interpolate(
                &self.outlines.screen[r.clone()],
                &self.outlines.values[r],
                c,
            ));
        }
        let (b1, b2) = match td.screen {
            Some([s1, s2]) => (s1.at_centre(x, y), s2.at_centre(x, y)),
            None => {
                let p = self.point(td, x, y);
                (td.g1.dot(p) + td.h1, td.g2.dot(p) + td.h2)
            }
        };
        let b0 = 1.0 - b1 - b2;
        let corners = if self.phong { &td.normals } else { &td.colours };
        corners[0] * b0 as f32 + corners[1] * b1 as f32 + corners[2] * b2 as f32
    }
}

/// `v.ceil()` without a call into libm (the baseline x86-64 target has no rounding
/// instruction): exact for every `|v| < 2^52`, and `v` itself beyond (already whole), NaN
/// for NaN.
#[inline]
fn ceil(v: f64) -> f64 {
    if v.abs() < 4_503_599_627_370_496.0 {
        let t = v as i64 as f64;
        if t < v { t + 1.0 } else { t }
    } else {
        v
    }
}

/// `v.floor()` as [`ceil`] does it.
#[inline]
fn floor(v: f64) -> f64 {
    -ceil(-v)
}

/// Rows per band of the parallel passes.
const BAND: u32 = 8;

/// The unit vector from view-space point `p` to the eye.
#[inline]
fn to_eye(view: &View<'_>, p: DVec3) -> DVec3 {
    if view.camera().is_perspective() {
        (-p).normalize_or_zero()
    } else {
        DVec3::Z
    }
}

/// The distinct values below `n` of `ids` (others, such as BACKGROUND, ignored), in
/// increasing order: marked in parallel, then collected; sorted instead where `ids` is much
/// shorter than `n` (a band of a large scene), so a band costs its own pixels, not the scene.
fn marked(n: usize, ids: &[u32]) -> Vec<u32> {
    use std::sync::atomic::{AtomicBool, Ordering};
    if ids.len().saturating_mul(8) < n {
        let mut v: Vec<u32> = ids.iter().copied().filter(|&i| (i as usize) < n).collect();
        v.par_sort_unstable();
        v.dedup();
        return v;
    }
    let seen: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
    ids.par_chunks(4096).for_each(|c| {
        for &i in c {
            if (i as usize) < n {
                seen[i as usize].store(true, Ordering::Relaxed);
            }
        }
    });
    (0..n as u32)
        .filter(|&i| seen[i as usize].load(Ordering::Relaxed))
        .collect()
}

/// The crossings of the scanline through `p` with `points`' edges nearest left and right of
/// `p` (inclusive), with the values interpolated along those edges.
#[allow(clippy::type_complexity)]
fn span_ends(
    points: &[DVec2],
    values: &[[f32; 3]],
    p: DVec2,
) -> (Option<(f64, [f32; 3])>, Option<(f64, [f32; 3])>) {
    let n = points.len();
    let mut left: Option<(f64, [f32; 3])> = None;
    let mut right: Option<(f64, [f32; 3])> = None;
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        if a.y == b.y || p.y < a.y.min(b.y) || p.y > a.y.max(b.y) {
            continue;
        }
        let t = (p.y - a.y) / (b.y - a.y);
        let x = a.x + (b.x - a.x) * t;
        let (va, vb) = (values[i], values[(i + 1) % n]);
        let t32 = t as f32;
        let v = [0, 1, 2].map(|k| va[k] + (vb[k] - va[k]) * t32);
        if x <= p.x && left.is_none_or(|l| x > l.0) {
            left = Some((x, v));
        }
        if x >= p.x && right.is_none_or(|r| x < r.0) {
            right = Some((x, v));
        }
    }
    (left, right)
}

/// The seed's interpolation of per-vertex `values` over a polygon (`points` in pixel
/// coordinates) at `p`: the values are interpolated along each edge that crosses the
/// scanline through `p`, then along the span between the crossings left and right of `p`
/// (Gouraud 1971; what incremental interpolation computes, written out). Over a triangle
/// this is linear interpolation in the image; over other polygons it depends on how the
/// polygon lies in the image. Outside the polygon the nearest crossing's value is used.
#[must_use]
pub fn scanline_interpolate(points: &[DVec2], values: &[[f32; 3]], p: DVec2) -> [f32; 3] {
    let n = points.len();
    match span_ends(points, values, p) {
        (Some((xl, vl)), Some((xr, vr))) => {
            if xr > xl {
                let t = ((p.x - xl) / (xr - xl)) as f32;
                [0, 1, 2].map(|k| vl[k] + (vr[k] - vl[k]) * t)
            } else {
                vl
            }
        }
        (Some((_, v)), None) | (None, Some((_, v))) => v,
        (None, None) => {
            // Above or below the polygon: the nearest vertex.
            let i = (0..n)
                .min_by(|&i, &j| {
                    (points[i] - p)
                        .length_squared()
                        .total_cmp(&(points[j] - p).length_squared())
                })
                .unwrap_or(0);
            values.get(i).copied().unwrap_or([0.0; 3])
        }
    }
}
