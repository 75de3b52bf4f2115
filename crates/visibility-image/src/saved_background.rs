//! The saved background z-buffer (the seed's frame coherence for the z-buffer, as in
//! animation systems since the 1970s): render the static part of a scene once, keep its
//! depths and triangles, and for each frame re-render only the moving objects over a copy.
//!
//! The static part is a set of objects; every frame's scene must hold them unchanged, with
//! the same face and triangle numbering (put them first), which [`SavedBackground::frame`]
//! checks. A frame starts from a copy of the saved nearness and triangles and z-buffers the
//! moving objects' clipped, set-up triangles over it with the z-buffer's rules (f64
//! nearness, `[near, far]` per pixel, ties to the smaller triangle index), so each frame is
//! the full render, bit for bit. Cost per frame: O(pixels) for the copy plus the moving
//! objects' triangles and fragments, against O(all triangles and fragments) for a full
//! render.

use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{Buffer, View, VisibleSet};

use raster_core::bands::{BAND, Bins, render_bands};

/// A frame's scene does not hold the saved static part unchanged.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("saved background: {0}")]
pub struct BackgroundError(String);

/// The static part of a view, rendered once.
#[derive(Debug, Clone)]
pub struct SavedBackground {
    width: u32,
    height: u32,
    is_static: Vec<bool>,
    // Per pixel: triangle and exact nearness of the static part.
    triangle: Vec<u32>,
    nearness: Vec<f64>,
    // The static triangles' view-space vertices, to check frames against.
    fingerprint: Vec<[glam::DVec3; 3]>,
}

/// Z-buffers the triangles of `view` selected by `objects` over `triangle`/`nearness`
/// (one band at a time, in parallel).
fn zbuffer_over(
    view: &View<'_>,
    objects: &[bool],
    triangle: &mut [u32],
    nearness: &mut [f64],
) -> u64 {
    let (w, h) = (view.width(), view.height());
    let (tris, _) = view.raster_triangles_of(objects);
    let bins = Bins::new(&tris, h);
    let (kmin, kmax) = view.nearness_range();
    let band = (BAND * w) as usize;
    triangle
        .par_chunks_mut(band)
        .zip(nearness.par_chunks_mut(band))
        .enumerate()
        .map(|(b, (tri, near))| {
            let y_lo = b as u32 * BAND;
            let y_hi = (y_lo + BAND).min(h);
            let mut frags = 0u64;
            for &i in bins.band(b) {
                let t = &tris[i as usize];
                t.for_each_pixel(y_lo, y_hi, |x, y| {
                    frags += 1;
                    let k = t.nearness.at_centre(x, y);
                    if !(k >= kmin && k <= kmax) {
                        return;
                    }
                    let p = ((y - y_lo) * w + x) as usize;
                    if tri[p] == NO_TRIANGLE || k > near[p] || (k == near[p] && t.triangle < tri[p])
                    {
                        near[p] = k;
                        tri[p] = t.triangle;
                    }
                });
            }
            frags
        })
        .sum()
}

fn static_triangles(view: &View<'_>, is_static: &[bool]) -> Vec<[glam::DVec3; 3]> {
    let scene = view.scene();
    (0..scene.triangles().len() as u32)
        .filter(|&t| {
            let f = scene.triangle_faces()[t as usize];
            is_static
                .get(scene.faces()[f as usize].object as usize)
                .copied()
                .unwrap_or(false)
        })
        .map(|t| view.triangle(t))
        .collect()
}

impl SavedBackground {
    /// Renders the objects of `view` marked in `is_static` (by object index) once.
    #[must_use]
    pub fn new(view: &View<'_>, is_static: &[bool]) -> Self {
        let n = (view.width() * view.height()) as usize;
        let mut triangle = vec![NO_TRIANGLE; n];
        let mut nearness = vec![f64::NEG_INFINITY; n];
        zbuffer_over(view, is_static, &mut triangle, &mut nearness);
        Self {
            width: view.width(),
            height: view.height(),
            is_static: is_static.to_vec(),
            triangle,
            nearness,
            fingerprint: static_triangles(view, is_static),
        }
    }

    /// The visible set of a frame: `view` is the frame's scene (the static part unchanged,
    /// numbered as before, the moving objects anywhere) seen by the same camera. Returns the
    /// visible set and the number of fragments drawn.
    ///
    /// # Errors
    /// [`BackgroundError`] when the frame's size or camera differs from the saved background's,
    /// or its static part is not the saved one.
    pub fn frame(&self, view: &View<'_>) -> Result<(VisibleSet, u64), BackgroundError> {
        if (view.width(), view.height()) != (self.width, self.height) {
            return Err(BackgroundError(format!(
                "the frame is {}x{}, the background {}x{}",
                view.width(),
                view.height(),
                self.width,
                self.height
            )));
        }
        if static_triangles(view, &self.is_static) != self.fingerprint {
            return Err(BackgroundError(
                "the frame's static objects (or the camera) differ from the saved ones".into(),
            ));
        }
        let moving: Vec<bool> = (0..view.scene().objects().len())
            .map(|o| !self.is_static.get(o).copied().unwrap_or(false))
            .collect();
        let h = view.height();
        let (tris, _) = view.raster_triangles_of(&moving);
        let bins = Bins::new(&tris, h);
        let (kmin, kmax) = view.nearness_range();
        // One pass per band: the saved band, then the moving triangles over it.
        let (visible, frags) = render_bands(view, |b, out| {
            let base = (out.y0 * out.width) as usize;
            let n = out.triangle.len();
            out.triangle.copy_from_slice(&self.triangle[base..base + n]);
            out.nearness.copy_from_slice(&self.nearness[base..base + n]);
            let (y_lo, w) = (out.y0, out.width);
            let y_hi = (y_lo + BAND).min(h);
            let mut frags = 0u64;
            for &i in bins.band(b) {
                let t = &tris[i as usize];
                t.for_each_pixel(y_lo, y_hi, |x, y| {
                    frags += 1;
                    let k = t.nearness.at_centre(x, y);
                    if !(k >= kmin && k <= kmax) {
                        return;
                    }
                    let p = ((y - y_lo) * w + x) as usize;
                    let (tp, kp) = (out.triangle[p], out.nearness[p]);
                    if tp == NO_TRIANGLE || k > kp || (k == kp && t.triangle < tp) {
                        out.put(x, y, t.triangle, k);
                    }
                });
            }
            frags
        });
        Ok((visible, frags))
    }

    /// The saved static part's triangles per pixel.
    ///
    /// # Panics
    /// Never: the saved buffer has `width * height` entries by construction.
    #[must_use]
    pub fn triangles(&self) -> Buffer<u32> {
        Buffer::from_vec(self.width, self.height, self.triangle.clone()).expect("size")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;
    use raster_core::HiddenSurface;

    #[test]
    fn every_frame_equals_a_full_render() {
        let first = testkit::scenes::spot_in_cornell_box(0.0, 96, 80);
        let statics = testkit::scenes::cornell_box_objects();
        let view = first.view().unwrap();
        let saved = SavedBackground::new(&view, &statics);
        for k in 0..6 {
            let shot = testkit::scenes::spot_in_cornell_box(f64::from(k) / 6.0, 96, 80);
            let view = shot.view().unwrap();
            let (frame, frags) = saved.frame(&view).unwrap();
            let full = ZBuffer {
                cull_backfaces: false,
                ..ZBuffer::default()
            }
            .render(&view)
            .visible;
            assert_eq!(frame, full, "frame {k}");
            assert!(frags > 0);
        }
        // A frame whose static part moved is refused.
        let mut moved = testkit::scenes::spot_in_cornell_box(0.5, 96, 80);
        moved.camera = moved
            .camera
            .translated(glam::DVec3::new(1.0, 0.0, 0.0))
            .unwrap();
        assert!(saved.frame(&moved.view().unwrap()).is_err());
    }
}
