//! The vertex and triangle stages that every rasterizing method shares: view-space triangles
//! clipped, snapped and set up for scan conversion, as one flat list in scene order
//! ([`View::raster_triangles`]) or binned by stripes of rows with small triangles already
//! resolved to their covered pixel centres ([`View::binned_triangles`], the z-buffer's path
//! on dense meshes).
//!
//! The vertex stage ([`View::screen_vertices`]) projects, outcodes and snaps every scene
//! position once (a vertex is shared by about six triangles of a mesh). The triangle stage
//! then decides, cheapest test first: back faces where culling is exact, triangles wholly
//! outside one clip plane, zero snapped area, bounds holding no pixel centre, and (binned
//! path) small triangles whose few centres are tested directly; only what survives pays for
//! its nearness plane and edge set-up. Triangles crossing a clip plane are clipped in
//! homogeneous space ([`crate::geom`]). Every test is exact integer or the same f64
//! arithmetic as the full set-up, so which path a triangle takes never changes which
//! centres it covers or the nearness there. Cost: O(vertices + triangles) plus O(pieces) per
//! clipped triangle; in parallel over fixed chunks, the output in scene order whatever the
//! thread count. Degenerate input: zero snapped area and edge-on planes are counted
//! (`degenerate`) and skipped.

use glam::DVec2;
use rayon::prelude::*;

use crate::geom::clip::{ClipScratch, ClipVolume};
use crate::raster::fixed::{ScreenPlane, snap};
use crate::raster::triangle::{NoCentres, RasterTriangle, SnappedTriangle, setup_triangle};
use crate::view::space::{PrepareReport, View};

/// A scene position after the vertex stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ScreenVertex {
    /// Snapped pixel coordinates ([`snap`]); meaningful only when `code == 0`.
    pub fixed: [i64; 2],
    /// Clip outcode ([`ClipVolume::outcode`]): bit `i` set when outside plane `i`.
    pub code: u8,
}

/// A pixel centre covered by a small triangle, found by the binned triangle stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelFragment {
    /// Pixel column.
    pub x: u32,
    /// Pixel row.
    pub y: u32,
    /// Scene triangle.
    pub triangle: u32,
    /// Nearness of the triangle's plane at the centre (as [`ScreenPlane::at_centre`]).
    pub nearness: f64,
}

/// Triangles whose bounding box holds at most this many pixel centres are resolved to
/// [`PixelFragment`]s by [`View::binned_triangles`].
pub const SMALL_TRIANGLE_PIXELS: u64 = 4;

/// The output of [`View::binned_triangles`]: per stripe of rows, the raster triangles that
/// touch it and the pixel fragments in it, each in scene order.
#[derive(Debug, Clone)]
pub struct BinnedTriangles {
    rows: u32,
    chunks: Vec<BinnedChunk>,
}

#[derive(Debug, Clone, Default)]
struct BinnedChunk {
    triangles: Vec<Vec<RasterTriangle>>,
    fragments: Vec<Vec<PixelFragment>>,
}

impl BinnedTriangles {
    /// Rows per stripe.
    #[must_use]
    pub fn rows(&self) -> u32 {
        self.rows
    }

    /// The raster triangles whose bounds touch stripe `s` (rows `s * rows ..`), in scene
    /// order; a triangle over several stripes is in each.
    pub fn triangles(&self, s: usize) -> impl Iterator<Item = &RasterTriangle> {
        self.chunks
            .iter()
            .flat_map(move |c| c.triangles.get(s).into_iter().flatten())
    }

    /// The pixel fragments of small triangles in stripe `s`, in scene order.
    pub fn fragments(&self, s: usize) -> impl Iterator<Item = &PixelFragment> {
        self.chunks
            .iter()
            .flat_map(move |c| c.fragments.get(s).into_iter().flatten())
    }
}

/// What the triangle stage makes of one scene triangle.
enum Piece {
    Triangle(RasterTriangle),
    Fragment(PixelFragment),
}

/// Scene triangles per unit of parallel work.
const CHUNK: usize = 8192;

struct Stage<'a, 'v> {
    view: &'a View<'v>,
    vertices: Vec<ScreenVertex>,
    /// Per face: may its back faces be culled (empty: none).
    cull: Vec<bool>,
    /// Per face: is it drawn (empty: all).
    included: Vec<bool>,
}

impl<'s> View<'s> {
    /// The vertex stage: every scene position projected, outcoded against the six clip
    /// planes and (when inside all) snapped to the fixed-point grid, in parallel.
    #[must_use]
    pub fn screen_vertices(&self) -> Vec<ScreenVertex> {
        let vol = self.clip_volume();
        self.view_positions()
            .par_iter()
            .map(|&p| {
                let c = self.to_clip(p);
                let code = vol.outcode(c);
                let fixed = if code == 0 {
                    let s = self.clip_to_screen(c);
                    [snap(s.x), snap(s.y)]
                } else {
                    [0, 0]
                };
                ScreenVertex { fixed, code }
            })
            .collect()
    }

    fn clip_volume(&self) -> ClipVolume {
        ClipVolume {
            near: self.camera().near(),
            far: self.camera().far(),
            sides: true,
        }
    }

    /// The screen-space triangles of the scene, clipped to the view volume and set up for
    /// scan conversion, in scene triangle order (parallel, deterministic). Computed anew on
    /// every call: it is the vertex stage of every rasterizing method and timed with it.
    #[must_use]
    pub fn raster_triangles(&self) -> (Vec<RasterTriangle>, PrepareReport) {
        self.raster_triangles_culled(&[])
    }

    /// [`View::raster_triangles`], leaving out the back faces of the objects marked in
    /// `cull` (by object index, as [`View::backface_cullable`] decides; missing means no).
    #[must_use]
    pub fn raster_triangles_culled(&self, cull: &[bool]) -> (Vec<RasterTriangle>, PrepareReport) {
        self.flat_triangles(&self.stage(cull, None))
    }

    /// [`View::raster_triangles`] of the objects marked in `objects` only (by object index;
    /// missing means no): for re-rendering the moving part of a scene over a saved static
    /// part.
    #[must_use]
    pub fn raster_triangles_of(&self, objects: &[bool]) -> (Vec<RasterTriangle>, PrepareReport) {
        self.flat_triangles(&self.stage(&[], Some(objects)))
    }

    /// The triangles of [`View::raster_triangles_culled`] binned by stripes of `rows` rows,
    /// with triangles whose bounds hold at most [`SMALL_TRIANGLE_PIXELS`] centres (and are
    /// not clipped) resolved to the [`PixelFragment`]s they cover. The same coverage and
    /// nearness as the flat list; triangles covering no centre are counted `empty`.
    ///
    /// # Panics
    /// When `rows` is 0.
    #[must_use]
    pub fn binned_triangles(&self, cull: &[bool], rows: u32) -> (BinnedTriangles, PrepareReport) {
        assert!(rows > 0, "stripes of at least one row");
        let stage = self.stage(cull, None);
        let n = self.scene().triangles().len();
        let stripes = self.height().div_ceil(rows) as usize;
        let per_chunk: Vec<(BinnedChunk, PrepareReport)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut out = BinnedChunk {
                    triangles: vec![Vec::new(); stripes],
                    fragments: vec![Vec::new(); stripes],
                };
                let mut rep = PrepareReport::default();
                let mut scratch = ClipScratch::default();
                for t in ci * CHUNK..((ci + 1) * CHUNK).min(n) {
                    stage.triangle(t, true, &mut scratch, &mut rep, &mut |p| match p {
                        Piece::Triangle(r) => {
                            for s in r.bbox[1] / rows..=r.bbox[3] / rows {
                                out.triangles[s as usize].push(r);
                            }
                        }
                        Piece::Fragment(f) => out.fragments[(f.y / rows) as usize].push(f),
                    });
                }
                (out, rep)
            })
            .collect();
        let mut rep = PrepareReport::default();
        let chunks = per_chunk
            .into_iter()
            .map(|(c, r)| {
                rep += r;
                c
            })
            .collect();
        (BinnedTriangles { rows, chunks }, rep)
    }

    fn stage(&self, cull: &[bool], only: Option<&[bool]>) -> Stage<'_, 's> {
        let per_face = |marks: &[bool]| -> Vec<bool> {
            self.scene()
                .faces()
                .iter()
                .map(|f| marks.get(f.object as usize).copied().unwrap_or(false))
                .collect()
        };
        Stage {
            view: self,
            vertices: self.screen_vertices(),
            cull: if cull.iter().any(|&c| c) {
                per_face(cull)
            } else {
                Vec::new()
            },
            included: only.map_or_else(Vec::new, per_face),
        }
    }

    fn flat_triangles(&self, stage: &Stage<'_, 's>) -> (Vec<RasterTriangle>, PrepareReport) {
        let n = self.scene().triangles().len();
        let per_chunk: Vec<(Vec<RasterTriangle>, PrepareReport)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut out = Vec::new();
                let mut rep = PrepareReport::default();
                let mut scratch = ClipScratch::default();
                for t in ci * CHUNK..((ci + 1) * CHUNK).min(n) {
                    stage.triangle(t, false, &mut scratch, &mut rep, &mut |p| {
                        if let Piece::Triangle(r) = p {
                            out.push(r);
                        }
                    });
                }
                (out, rep)
            })
            .collect();
        let mut tris = Vec::with_capacity(per_chunk.iter().map(|(o, _)| o.len()).sum());
        let mut rep = PrepareReport::default();
        for (o, r) in per_chunk {
            tris.extend(o);
            rep += r;
        }
        (tris, rep)
    }
}

impl Stage<'_, '_> {
    /// Runs scene triangle `t` through the triangle stage, handing what it makes to `sink`.
    fn triangle(
        &self,
        t: usize,
        small: bool,
        scratch: &mut ClipScratch,
        rep: &mut PrepareReport,
        sink: &mut impl FnMut(Piece),
    ) {
        let view = self.view;
        let scene = view.scene();
        let face = scene.triangle_faces()[t];
        if !self.included.is_empty() && !self.included[face as usize] {
            return;
        }
        rep.triangles += 1;
        let idx = scene.triangles()[t];
        let positions = view.view_positions();
        let v = || idx.map(|i| positions[i as usize]);
        if !self.cull.is_empty() && self.cull[face as usize] && view.is_back_facing(&v()) {
            rep.backfaces_culled += 1;
            return;
        }
        let sv = idx.map(|i| self.vertices[i as usize]);
        let (and, or) = (
            sv[0].code & sv[1].code & sv[2].code,
            sv[0].code | sv[1].code | sv[2].code,
        );
        if and != 0 {
            rep.culled += 1;
            return;
        }
        let (w, h) = (view.width(), view.height());
        let t32 = t as u32;
        if or == 0 {
            let snapped = match SnappedTriangle::new(sv.map(|s| s.fixed), w, h) {
                Ok(s) => s,
                Err(NoCentres::ZeroArea) => {
                    rep.degenerate += 1;
                    return;
                }
                Err(NoCentres::Empty) => {
                    rep.empty += 1;
                    return;
                }
            };
            if small && snapped.bbox_pixels() <= SMALL_TRIANGLE_PIXELS {
                let [x0, y0, x1, y1] = snapped.bbox;
                let mut plane: Option<Option<ScreenPlane>> = None;
                let mut any = false;
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        if !snapped.covers(x, y) {
                            continue;
                        }
                        let Some(p) = *plane.get_or_insert_with(|| view.nearness_plane(v())) else {
                            rep.degenerate += 1;
                            return;
                        };
                        any = true;
                        sink(Piece::Fragment(PixelFragment {
                            x,
                            y,
                            triangle: t32,
                            nearness: p.at_centre(x, y),
                        }));
                    }
                }
                if any {
                    rep.small += 1;
                } else {
                    rep.empty += 1;
                }
                return;
            }
            let Some(plane) = view.nearness_plane(v()) else {
                rep.degenerate += 1;
                return;
            };
            rep.raster_triangles += 1;
            sink(Piece::Triangle(snapped.setup(plane, t32, face)));
            return;
        }
        let vv = v();
        let Some(plane) = view.nearness_plane(vv) else {
            rep.degenerate += 1;
            return;
        };
        rep.clipped += 1;
        let Some(poly) = view.clip_polygon(vv, true, scratch) else {
            rep.culled += 1;
            return;
        };
        let s0 = view.clip_to_screen(poly[0]);
        for i in 1..poly.len() - 1 {
            let s: [DVec2; 3] = [
                s0,
                view.clip_to_screen(poly[i]),
                view.clip_to_screen(poly[i + 1]),
            ];
            match setup_triangle(s, plane, t32, face, w, h) {
                Some(r) => {
                    rep.raster_triangles += 1;
                    sink(Piece::Triangle(r));
                }
                None => rep.empty += 1,
            }
        }
    }
}
