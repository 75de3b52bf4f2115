//! Flat, Gouraud and Phong shading of any visible set, so every hidden-surface method is
//! shaded the same way.
//!
//! Flat (Bouknight 1970): the model once per face, at its centroid, with its face normal.
//! Gouraud (1971): the model at every corner of a face, with that corner's normal, and the
//! intensities interpolated. Phong (1975): the corner normals interpolated, renormalised, and
//! the model evaluated at every pixel centre. Interpolation is in screen space, as the seed
//! does it: over a triangle, linearly in the image (what incremental interpolation along
//! the edges and then along each span computes), and over a polygon of more vertices along
//! the edges that cross the pixel's scanline and then along the span between the two
//! crossings around the pixel ([`scanline_interpolate`], which depends on how the polygon
//! lies in the image: the seed's known weakness). Along a span this is computed
//! incrementally (Gouraud's and Phong's constant increment per pixel, [`scanline_span`]): the
//! closed form at the span's first pixel, then one addition per pixel, within (k + 8) u V of
//! the closed form at the k-th pixel ([`Interpolation::ScreenClosed`] is the closed form at
//! every pixel; a span's first pixel is not stepped down the edges from the row above). Or,
//! as an option, perspective-correct
//! over the triangles of the shared triangulation. Faces that cross the plane of the eye
//! (in a perspective view) are interpolated perspective-correctly whatever the option, on
//! all their triangles alike (their vertices have no projection). The shaded point of a pixel is the exact point of its face under the pixel
//! centre (the intersection of the centre ray with the triangle's plane, in f64), never an
//! interpolated depth; so Phong shading with face normals is the model evaluated exactly at
//! every visible point. Faces are two-sided: a face seen from behind ([`View::facing`]) is
//! shaded with its normals turned toward the eye. Cost: O(visible faces or corners) model
//! evaluations for flat and Gouraud, O(pixels) for Phong, in parallel; the result does not
//! depend on the thread count.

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
    /// Linearly in the image, over polygons by scanlines (the seed's), incrementally along
    /// each span: the value at a span's first pixel, then one constant increment per pixel.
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

/// An incremental span of [`Interpolation::Screen`]: its triangle (or its polygon face,
/// with the top bit set), the row and the pixel it last shaded, the value there, its
/// increment per pixel, and the last pixel-centre x the span reaches (the crossing of the
/// polygon edge that ends it).
#[derive(Debug, Clone, Copy)]
struct Span {
    key: u32,
    row: u32,
    x: u32,
    value: Vec3,
    step: Vec3,
    end: f64,
}

/// Per visible polygon face (more than three vertices) under screen interpolation.
#[derive(Debug, Clone)]
struct Poly {
    screen: Vec<DVec2>,
    normals: Vec<[f32; 3]>,
    colours: Vec<[f32; 3]>,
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
    /// out. Each pixel gets exactly the value [`Shader::shade`] gives it in the whole frame
    /// (shading never looks past a pixel's own row), so an image shaded band by band equals
    /// the whole-frame image bit for bit; the counters are the band's (a flat face seen in
    /// several bands is evaluated in each).
    ///
    /// # Panics
    /// When the band does not lie in `view` (another width, or rows below its last).
    #[must_use]
    pub fn shade_rows(&self, view: &View<'_>, y0: u32, visible: &VisibleSet) -> Shaded {
        assert!(
            visible.width() == view.width()
                && u64::from(y0) + u64::from(visible.height()) <= u64::from(view.height()),
            "band outside the view"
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
        // Pixels of Gouraud and Phong shading found by one increment along their span.
        let mut span_steps = 0u64;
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
                let (slot, tris, polys, mut counts) = self.prepare(view, &model, tris_buf);

                let phong = self.options.shading == Shading::Phong;
                let tri_ids = tris_buf.as_slice();
                // Pixel rays without divisions: the view-space direction (or origin, for
                // an orthographic view) is affine in the pixel position.
                // (Of the whole view: a band is only some of its rows.)
                let (vw, vh) = (f64::from(view.width()), f64::from(view.height()));
                let (hx, hy) = view.camera().half_extent(vw / vh);
                let (ax, ay) = (2.0 * hx / vw, -2.0 * hy / vh);
                let persp = view.camera().is_perspective();
                let incremental = self.options.interpolation == Interpolation::Screen;
                let (pixels, pc, pc_steps) = image
                    .as_mut_slice()
                    .par_chunks_mut(band)
                    .enumerate()
                    .map(|(b, out)| {
                        let mut tc = TermCounts::default();
                        let mut n = 0u64;
                        let mut span: Option<Span> = None;
                        let mut steps = 0u64;
                        for (i, px) in out.iter_mut().enumerate() {
                            let t = tri_ids[b * band + i];
                            if t == NO_TRIANGLE {
                                span = None;
                                continue;
                            }
                            n += 1;
                            let (x, y) = (
                                (i % w as usize) as u32,
                                y0 + b as u32 * BAND + (i / w as usize) as u32,
                            );
                            let td = &tris[slot[t as usize] as usize];
                            // The exact point under the centre, in view space (Phong, and
                            // perspective-correct interpolation).
                            let q = DVec2::new(
                                (f64::from(x) + 0.5) * ax - hx,
                                (f64::from(y) + 0.5) * ay + hy,
                            );
                            // Only Phong and the perspective-correct barycentrics need it
                            // (Gouraud's incremental spans never do).
                            let point = || {
                                let depth = view.nearness_to_depth(td.nearness.at_centre(x, y));
                                match td.edge_on {
                                    Some(v0) => v0,
                                    None if persp => DVec3::new(q.x * depth, q.y * depth, -depth),
                                    None => DVec3::new(q.x, q.y, -depth),
                                }
                            };
                            let poly = td.polygon.map(|i| &polys[i as usize]);
                            let interp = |corners: &[Vec3; 3], vertices: Option<&Vec<[f32; 3]>>| {
                                if let (Some(pp), Some(vals)) = (poly, vertices) {
                                    let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                                    return Vec3::from(scanline_interpolate(&pp.screen, vals, c));
                                }
                                let (b1, b2) = match td.screen {
                                    Some([s1, s2]) => (s1.at_centre(x, y), s2.at_centre(x, y)),
                                    None => {
                                        let p = point();
                                        (td.g1.dot(p) + td.h1, td.g2.dot(p) + td.h2)
                                    }
                                };
                                let b0 = 1.0 - b1 - b2;
                                corners[0] * b0 as f32
                                    + corners[1] * b1 as f32
                                    + corners[2] * b2 as f32
                            };
                            // The span's first pixel by the closed form, with the increment
                            // per pixel and the last centre x the span reaches.
                            let first = |corners: &[Vec3; 3], vertices: Option<&Vec<[f32; 3]>>| {
                                if let (Some(pp), Some(vals)) = (poly, vertices) {
                                    let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                                    let (v, d, end) = scanline_span(&pp.screen, vals, c);
                                    return (Vec3::from(v), Vec3::from(d), end);
                                }
                                let [s1, s2] = td.screen.expect("screen planes");
                                let (a1, a2) = (s1.a as f32, s2.a as f32);
                                let step =
                                    (corners[1] - corners[0]) * a1 + (corners[2] - corners[0]) * a2;
                                (interp(corners, None), step, f64::INFINITY)
                            };
                            let stepped = incremental
                                && td.edge_on.is_none()
                                && (td.screen.is_some() || poly.is_some());
                            let mut value =
                                |corners: &[Vec3; 3], vertices: Option<&Vec<[f32; 3]>>| {
                                    if !stepped {
                                        span = None;
                                        return interp(corners, vertices);
                                    }
                                    // A polygon face's span runs over all its triangles.
                                    let key = td.polygon.map_or(t, |i| i | 1 << 31);
                                    if let Some(sp) = span.as_mut()
                                        && sp.key == key
                                        && sp.row == y
                                        && sp.x + 1 == x
                                        && f64::from(x) + 0.5 <= sp.end
                                    {
                                        sp.x = x;
                                        sp.value += sp.step;
                                        steps += 1;
                                        return sp.value;
                                    }
                                    let (v, step, end) = first(corners, vertices);
                                    span = Some(Span {
                                        key,
                                        row: y,
                                        x,
                                        value: v,
                                        step,
                                        end,
                                    });
                                    v
                                };
                            *px = if phong {
                                let nrm = value(&td.normals, poly.map(|p| &p.normals))
                                    .as_dvec3()
                                    .normalize_or_zero();
                                let v = if persp {
                                    -DVec3::new(q.x, q.y, -1.0).normalize()
                                } else {
                                    DVec3::Z
                                };
                                model
                                    .evaluate_rgb(td.material, point(), nrm, v, &mut tc)
                                    .to_array()
                            } else {
                                value(&td.colours, poly.map(|p| &p.colours)).to_array()
                            };
                        }
                        (n, tc, steps)
                    })
                    .reduce(
                        || (0, TermCounts::default(), 0),
                        |mut a, b| {
                            a.0 += b.0;
                            a.1.add(&b.1);
                            a.2 += b.2;
                            a
                        },
                    );
                counts.add(&pc);
                span_steps = pc_steps;

                (pixels, counts)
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
            let s = self.shade(view, layer);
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
    ) -> (Vec<u32>, Vec<Tri>, Vec<Poly>, TermCounts) {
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
        // Polygon faces under screen interpolation, once each.
        let poly_faces: Vec<u32> = if screen {
            faces
                .iter()
                .copied()
                .filter(|&f| {
                    let verts = scene.face_vertices(f);
                    verts.len() > 3 && projects(f)
                })
                .collect()
        } else {
            Vec::new()
        };
        let polys: Vec<(Poly, TermCounts)> = poly_faces
            .par_iter()
            .map(|&f| {
                let face = &scene.faces()[f as usize];
                let back = view.face_facing(f) == Side::Back;
                let mut tc = TermCounts::default();
                let mut normals = Vec::with_capacity(face.len as usize);
                let mut colours = Vec::with_capacity(face.len as usize);
                let mut screen = Vec::with_capacity(face.len as usize);
                for (i, &v) in scene.face_vertices(f).iter().enumerate() {
                    let (n, c) = corner_value(f, back, face.start + i as u32, v, &mut tc);
                    normals.push(n.to_array());
                    colours.push(c.to_array());
                    screen.push(view.project(vp[v as usize]));
                }
                (
                    Poly {
                        screen,
                        normals,
                        colours,
                    },
                    tc,
                )
            })
            .collect();
        let tris: Vec<(Tri, TermCounts)> = list
            .par_iter()
            .map(|&t| {
                let f = tf[t as usize];
                let v = view.triangle(t);
                let idx = scene.triangles()[t as usize];
                let corners = scene.triangle_corners()[t as usize];
                let mut tc = TermCounts::default();
                let polygon = poly_faces.binary_search(&f).ok().map(|i| i as u32);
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
                let screen_planes = (screen && projects(f) && !degenerate)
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
                (
                    Tri {
                        material: scene.faces()[f as usize].material,
                        nearness: view.nearness_plane(v).unwrap_or(ScreenPlane {
                            a: 0.0,
                            b: 0.0,
                            c: 0.0,
                        }),
                        // Edge-on or degenerate: no plane to intersect; its pixels (only
                        // ever a tie) are shaded at its first vertex.
                        edge_on: (view.nearness_plane(v).is_none() || degenerate).then_some(v[0]),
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
        let mut counts = TermCounts::default();
        let tris = tris
            .into_iter()
            .map(|(t, tc)| {
                counts.add(&tc);
                t
            })
            .collect();
        let polys = polys
            .into_iter()
            .map(|(p, tc)| {
                counts.add(&tc);
                p
            })
            .collect();
        (slot, tris, polys, counts)
    }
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

/// [`scanline_interpolate`] at `p` with what incremental interpolation along the span needs:
/// the value, its increment per pixel along the span (0 where `p` is on no span: outside the
/// polygon, or a span of zero length), and the x of the span's right end (`p.x` where there
/// is no span).
#[must_use]
pub fn scanline_span(points: &[DVec2], values: &[[f32; 3]], p: DVec2) -> ([f32; 3], [f32; 3], f64) {
    match span_ends(points, values, p) {
        (Some((xl, vl)), Some((xr, vr))) if xr > xl => {
            let t = ((p.x - xl) / (xr - xl)) as f32;
            let per = (1.0 / (xr - xl)) as f32;
            (
                [0, 1, 2].map(|k| vl[k] + (vr[k] - vl[k]) * t),
                [0, 1, 2].map(|k| (vr[k] - vl[k]) * per),
                xr,
            )
        }
        _ => (scanline_interpolate(points, values, p), [0.0; 3], p.x),
    }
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
