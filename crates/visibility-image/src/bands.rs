//! Bands of image rows, the unit of parallel work of the rasterizing methods: triangles
//! binned by the bands their bounding boxes touch (a counting sort that keeps scene order
//! inside each band), and each band's slice of the output, written by one thread only, so
//! results never depend on the thread count.

use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{BACKGROUND, Buffer, RasterTriangle, View, VisibleSet};

use crate::zbuffer::clamp_depth;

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
        let bands = height.div_ceil(BAND) as usize;
        let mut start = vec![0u32; bands + 1];
        for t in tris {
            for b in (t.bbox[1] / BAND)..=(t.bbox[3] / BAND) {
                start[b as usize + 1] += 1;
            }
        }
        for b in 0..bands {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[bands] as usize];
        for (i, t) in tris.iter().enumerate() {
            for b in (t.bbox[1] / BAND)..=(t.bbox[3] / BAND) {
                items[fill[b as usize] as usize] = i as u32;
                fill[b as usize] += 1;
            }
        }
        Self { start, items }
    }

    /// The triangles touching band `b`, in scene order.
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
    /// Nearness per pixel, where a triangle is seen.
    pub nearness: Vec<f64>,
}

impl BandOut<'_> {
    /// Sets pixel `(x, y)` of the band to triangle `t` at nearness `k`.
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
    let (w, h) = (view.width(), view.height());
    let tri_faces = view.scene().triangle_faces();
    let mut ids = Buffer::new(w, h, BACKGROUND);
    let mut depth = Buffer::new(w, h, f32::INFINITY);
    let mut triangles = Buffer::new(w, h, NO_TRIANGLE);
    let band_px = (rows * w) as usize;
    let total = ids
        .as_mut_slice()
        .par_chunks_mut(band_px)
        .zip(depth.as_mut_slice().par_chunks_mut(band_px))
        .zip(triangles.as_mut_slice().par_chunks_mut(band_px))
        .enumerate()
        .map(|(b, ((id_band, depth_band), tri_band))| {
            let n = tri_band.len();
            let mut out = BandOut {
                y0: b as u32 * rows,
                width: w,
                triangle: tri_band,
                nearness: vec![0.0; n],
            };
            let c = fill(b, &mut out);
            for p in 0..n {
                let t = out.triangle[p];
                if t != NO_TRIANGLE {
                    id_band[p] = tri_faces[t as usize];
                    depth_band[p] = clamp_depth(view.nearness_to_depth(out.nearness[p]));
                }
            }
            c
        })
        .reduce(C::default, |mut a, b| {
            a += b;
            a
        });
    (
        VisibleSet::from_parts(ids, depth)
            .and_then(|v| v.with_triangles(triangles))
            .expect("same size"),
        total,
    )
}
