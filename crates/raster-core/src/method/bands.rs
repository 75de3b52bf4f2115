//! Bands of image rows, the unit of parallel work of every rasterizing method (the image-space
//! and the list-priority families): triangles binned by the bands their bounding boxes touch
//! (a counting sort that keeps scene order inside each band), and each band's slice of the
//! output, written by one thread only, so results never depend on the thread count.

use rayon::prelude::*;

use crate::method::visible::{NO_TRIANGLE, VisibleSet};
use crate::raster::framebuffer::Buffer;
use crate::raster::triangle::RasterTriangle;
use crate::scene::mesh::BACKGROUND;
use crate::view::space::View;

/// A view depth stored as f32: beyond f32's range (possible only with a far plane beyond
/// it) it saturates at `f32::MAX` rather than reading as the background's infinity; NaN
/// stays NaN (so a bug shows).
#[must_use]
#[inline]
pub fn clamp_depth(d: f64) -> f32 {
    let f = d as f32;
    if f > f32::MAX { f32::MAX } else { f }
}

/// Rows per band.
pub const BAND: u32 = 8;

/// Triangles binned into bands of [`BAND`] rows.
#[derive(Debug, Clone)]
pub struct Bins {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Bins {
    /// Bins `tris` (indices into it) for an image `height` rows high.
    #[must_use]
    pub fn new(tris: &[RasterTriangle], height: u32) -> Self {
        Self::from_rows(tris.iter().map(|t| (t.bbox[1], t.bbox[3])), height)
    }

    /// Bins items by their inclusive row ranges `(first, last)` (any shape that knows its
    /// rows: polygons, fragments), keeping their order inside each band.
    #[must_use]
    pub fn from_rows(rows: impl Iterator<Item = (u32, u32)> + Clone, height: u32) -> Self {
        let bands = height.div_ceil(BAND) as usize;
        let mut start = vec![0u32; bands + 1];
        for (y0, y1) in rows.clone() {
            for b in (y0 / BAND)..=(y1 / BAND) {
                start[b as usize + 1] += 1;
            }
        }
        for b in 0..bands {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[bands] as usize];
        for (i, (y0, y1)) in rows.enumerate() {
            for b in (y0 / BAND)..=(y1 / BAND) {
                items[fill[b as usize] as usize] = i as u32;
                fill[b as usize] += 1;
            }
        }
        Self { start, items }
    }

    /// The items touching band `b`, in their order.
    #[must_use]
    pub fn band(&self, b: usize) -> &[u32] {
        &self.items[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

/// One band's share of the output: per pixel the scene triangle seen and the exact nearness
/// there (larger is nearer).
#[derive(Debug)]
pub struct BandOut<'a> {
    /// First row.
    pub y0: u32,
    /// Image width.
    pub width: u32,
    /// Scene triangle per pixel ([`NO_TRIANGLE`] for none).
    pub triangle: &'a mut [u32],
    /// Nearness per pixel, where a triangle is seen (scratch reused between bands: read
    /// only where `triangle` is set).
    pub nearness: &'a mut [f64],
}

impl BandOut<'_> {
    /// Sets pixel `(x, y)` of the band to triangle `t` (a face id under
    /// [`render_face_bands`]) at nearness `k`.
    #[inline]
    pub fn put(&mut self, x: u32, y: u32, t: u32, k: f64) {
        let p = ((y - self.y0) * self.width + x) as usize;
        self.triangle[p] = t;
        self.nearness[p] = k;
    }
}

/// Runs `fill(band index, output)` on every band of [`BAND`] rows in parallel and assembles
/// the visible set: face ids from the triangles, depths from the nearness. Returns the
/// visible set and the sum of what `fill` returned.
pub fn render_bands<C: Send + Default + std::ops::AddAssign>(
    view: &View<'_>,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
) -> (VisibleSet, C) {
    render_bands_of(view, BAND, fill)
}

/// [`render_bands`] with bands of `rows` rows.
pub fn render_bands_of<C: Send + Default + std::ops::AddAssign>(
    view: &View<'_>,
    rows: u32,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
) -> (VisibleSet, C) {
    assemble(view, rows, true, fill)
}

/// [`render_bands`] for methods that work on polygons rather than scene triangles: `fill`
/// puts face ids ([`BandOut::put`] takes a face id here), and the visible set has no
/// triangle ids ([`VisibleSet::attach_surface`] finds them when shading needs them).
pub fn render_face_bands<C: Send + Default + std::ops::AddAssign>(
    view: &View<'_>,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
) -> (VisibleSet, C) {
    assemble(view, BAND, false, fill)
}

/// [`render_face_bands`] with bands of `rows` rows.
pub fn render_face_bands_of<C: Send + Default + std::ops::AddAssign>(
    view: &View<'_>,
    rows: u32,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
) -> (VisibleSet, C) {
    assemble(view, rows, false, fill)
}

fn assemble<C: Send + Default + std::ops::AddAssign>(
    view: &View<'_>,
    rows: u32,
    triangles_put: bool,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
) -> (VisibleSet, C) {
    let (w, h) = (view.width(), view.height());
    // Zeroed (lazily mapped) buffers, every pixel then written by its band in parallel: a
    // serial fill of three full-size buffers cost more than a band's whole raster on large
    // images.
    let n_px = w as usize * h as usize;
    let mut ids = Buffer::from_vec(w, h, vec![0u32; n_px]).expect("size");
    let mut depth = Buffer::from_vec(w, h, vec![0f32; n_px]).expect("size");
    let mut triangles = Buffer::from_vec(w, h, vec![0u32; n_px]).expect("size");
    let band_px = (rows * w) as usize;
    let total = ids
        .as_mut_slice()
        .par_chunks_mut(band_px)
        .zip(depth.as_mut_slice().par_chunks_mut(band_px))
        .zip(triangles.as_mut_slice().par_chunks_mut(band_px))
        .enumerate()
        .map_init(
            Vec::new,
            |scratch: &mut Vec<f64>, (b, ((id_band, depth_band), tri_band))| {
                let n = tri_band.len();
                // One nearness buffer per worker, reused from band to band (a fresh one per band
                // cost page faults on every frame).
                scratch.resize(band_px, 0.0);
                tri_band.fill(NO_TRIANGLE);
                let mut out = BandOut {
                    y0: b as u32 * rows,
                    width: w,
                    triangle: tri_band,
                    nearness: &mut scratch[..n],
                };
                let c = fill(b, &mut out);
                finish_band(view, triangles_put, &mut out, id_band, depth_band);
                c
            },
        )
        .reduce(C::default, |mut a, b| {
            a += b;
            a
        });
    let visible = VisibleSet::from_parts(ids, depth);
    let visible = if triangles_put {
        visible.and_then(|v| v.with_triangles(triangles))
    } else {
        visible
    };
    (visible.expect("same size"), total)
}

/// Turns a band's output into its ids and depths: the face of each triangle put (or the
/// face id put, with `triangle` then cleared when `triangles_put` is false) and the view
/// depth of its nearness; BACKGROUND and +inf elsewhere.
fn finish_band(
    view: &View<'_>,
    triangles_put: bool,
    out: &mut BandOut<'_>,
    id_band: &mut [u32],
    depth_band: &mut [f32],
) {
    let tri_faces = view.scene().triangle_faces();
    for p in 0..out.triangle.len() {
        let t = out.triangle[p];
        if t != NO_TRIANGLE {
            id_band[p] = if triangles_put {
                tri_faces[t as usize]
            } else {
                out.triangle[p] = NO_TRIANGLE;
                t
            };
            depth_band[p] = clamp_depth(view.nearness_to_depth(out.nearness[p]));
        } else {
            id_band[p] = BACKGROUND;
            depth_band[p] = f32::INFINITY;
        }
    }
}

/// What [`stream_bands`] did besides handing out the bands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Streamed<C> {
    /// The sum of what `fill` returned.
    pub total: C,
    /// Bands handed out.
    pub bands: u64,
    /// The most bytes of nearness (depth) buffer held at once: the capacities of the
    /// per-band buffers, `in_flight` of them at most, each `width * rows` f64 values.
    pub depth_buffer_bytes: u64,
}

/// The streaming form of [`render_bands_of`] (the scanline z-buffer's, memory O(width x
/// rows x in_flight) instead of O(width x height)): runs `fill(band index, output)` on the
/// bands of `rows` rows, `in_flight` bands at a time in parallel (each with its own
/// nearness buffer of one band, reused for the next group), and hands each band's visible
/// set (`width x rows` pixels, the last band shorter; its row 0 is image row `y0`; with
/// the triangles `fill` put) to `each(y0, band)`, in order from the top. The bands are the
/// same whatever `in_flight` and the thread count. Stops at the first error of `each`.
///
/// # Errors
/// The first error `each` returns.
///
/// # Panics
/// Never: every band's buffers are made `width x` its rows.
pub fn stream_bands<C: Send + Default + std::ops::AddAssign, E>(
    view: &View<'_>,
    rows: std::num::NonZeroU32,
    in_flight: std::num::NonZeroUsize,
    fill: impl Fn(usize, &mut BandOut<'_>) -> C + Sync,
    mut each: impl FnMut(u32, VisibleSet) -> Result<(), E>,
) -> Result<Streamed<C>, E> {
    let (w, h) = (view.width(), view.height());
    let rows = rows.get();
    let bands = h.div_ceil(rows) as usize;
    let mut scratch: Vec<Vec<f64>> = (0..in_flight.get().min(bands))
        .map(|_| Vec::new())
        .collect();
    let mut total = C::default();
    let mut depth_buffer_bytes = 0u64;
    for group in (0..bands).step_by(scratch.len().max(1)) {
        let done: Vec<(u32, VisibleSet, C)> = scratch
            .par_iter_mut()
            .enumerate()
            .filter(|(i, _)| group + i < bands)
            .map(|(i, near)| {
                let b = group + i;
                let y0 = b as u32 * rows;
                let n = ((rows.min(h - y0)) * w) as usize;
                near.resize(n, 0.0);
                let mut tri = vec![NO_TRIANGLE; n];
                let mut ids = vec![0u32; n];
                let mut depth = vec![0f32; n];
                let mut out = BandOut {
                    y0,
                    width: w,
                    triangle: &mut tri,
                    nearness: &mut near[..n],
                };
                let c = fill(b, &mut out);
                finish_band(view, true, &mut out, &mut ids, &mut depth);
                let bh = (n / w as usize) as u32;
                let set = VisibleSet::from_parts(
                    Buffer::from_vec(w, bh, ids).expect("size"),
                    Buffer::from_vec(w, bh, depth).expect("size"),
                )
                .and_then(|v| v.with_triangles(Buffer::from_vec(w, bh, tri).expect("size")))
                .expect("same size");
                (y0, set, c)
            })
            .collect();
        depth_buffer_bytes = depth_buffer_bytes.max(
            scratch
                .iter()
                .map(|v| (v.capacity() * std::mem::size_of::<f64>()) as u64)
                .sum(),
        );
        for (y0, set, c) in done {
            total += c;
            each(y0, set)?;
        }
    }
    Ok(Streamed {
        total,
        bands: bands as u64,
        depth_buffer_bytes,
    })
}
