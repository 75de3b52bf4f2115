//! The scanline z-buffer (Myers 1975, as Foley, van Dam, Feiner and Hughes 1990 describe the
//! scan-line z-buffer; the lecture's
//! "possibilitat de restringir els càlculs per línia d'escombrat minimitzant memòria"): the
//! z-buffer restricted to one band of `B` rows at a time, so its depth buffer holds
//! `width x B` values instead of `width x height`; `B = 1` is the one-scanline buffer.
//!
//! Triangles come clipped, set up and binned as the z-buffer's ([`View::binned_triangles`])
//! by stripes of `S` rows, `S` the smallest multiple of `B` not under the z-buffer's 32, so
//! every band lies in one stripe; each band rasterizes its stripe's fragments and spans in
//! its rows with the z-buffer's own kernel (fixed-point edge functions, top-left rule; exact
//! f64 nearness from the plane of the unclipped triangle; ties to the smaller triangle index,
//! so the smaller face id; fragments outside `[near, far]` rejected per pixel; degenerate
//! triangles skipped and counted; back faces culled only where exact). So the visible set is
//! the z-buffer's, bit for bit, for every `B`. Bands are done `in_flight` at a time in
//! parallel ([`raster_core::bands::stream_bands`]) and handed out in order from the top
//! ([`ScanlineZBuffer::render_bands`]), so a caller that shades and writes band by band never
//! holds the whole frame. Cost: the z-buffer's, O(n) setup plus O(covered pixels), plus one
//! pass over a stripe's triangle list per band (`S / B` passes per stripe); memory
//! O(width x B x in_flight) for the depth buffer and the band's visible set, plus the binned
//! triangles (O(n x stripes touched)). Depth is kept only as exact f64 nearness (the
//! z-buffer's [`crate::zbuffer::DepthStorage::F64`]); the storage knob stays the z-buffer's.

use std::num::{NonZeroU32, NonZeroUsize};

use raster_core::bands::{Streamed, stream_bands};
use raster_core::{Domain, HiddenSurface, Rendered, Report, View, VisibleSet};

use crate::zbuffer::{STRIPE, fill_rows};

/// The scanline z-buffer method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScanlineZBuffer {
    /// Rows per band (`B`): the depth buffer is `width x B`.
    pub band: NonZeroU32,
    /// Bands rasterized at once (each with its own depth buffer); `None`: one per thread.
    /// Never changes the result.
    pub in_flight: Option<NonZeroUsize>,
    /// Leave out back faces where that is exact ([`View::backface_cullable`]), as the
    /// z-buffer does; never changes the result.
    pub cull_backfaces: bool,
}

/// The default band: 32 rows (4096 x 32 x 8 bytes = 1 MB of depth per band).
pub const DEFAULT_BAND: NonZeroU32 = NonZeroU32::new(32).expect("non-zero");

impl Default for ScanlineZBuffer {
    fn default() -> Self {
        Self {
            band: DEFAULT_BAND,
            in_flight: None,
            cull_backfaces: true,
        }
    }
}

impl ScanlineZBuffer {
    /// The method with bands of `band` rows.
    #[must_use]
    pub fn with_band(band: NonZeroU32) -> Self {
        Self {
            band,
            ..Self::default()
        }
    }

    /// Rasterizes `view` band by band and hands each band's visible set to `each(y0, band)`
    /// in order from the top: `width x B` pixels (the last band shorter), row 0 being image
    /// row `y0`, with the scene triangle per pixel (what shading needs). Returns the report:
    /// the z-buffer's counters plus `bands`, `band_rows`, `stripe_rows` and
    /// `depth_buffer_bytes` (the most bytes of depth buffer held at once).
    ///
    /// # Errors
    /// The first error `each` returns; no band after it is rasterized.
    pub fn render_bands<E>(
        &self,
        view: &View<'_>,
        each: impl FnMut(u32, VisibleSet) -> Result<(), E>,
    ) -> Result<Report, E> {
        let b = self.band.get();
        // The smallest multiple of B not under the z-buffer's stripe: every band in one stripe.
        let stripe = b * STRIPE.div_ceil(b);
        let cull = if self.cull_backfaces {
            view.backface_cullable()
        } else {
            Vec::new()
        };
        let (binned, prep) = view.binned_triangles(&cull, stripe);
        let range = view.nearness_range();
        let h = view.height();
        let in_flight = self.in_flight.unwrap_or_else(|| {
            NonZeroUsize::new(rayon::current_num_threads()).unwrap_or(NonZeroUsize::MIN)
        });
        let Streamed {
            total: fragments,
            bands,
            depth_buffer_bytes,
        } = stream_bands(
            view,
            self.band,
            in_flight,
            |_, out| {
                let y_hi = (out.y0 + b).min(h);
                let s = (out.y0 / stripe) as usize;
                fill_rows(&binned, s, y_hi, out, range, Vec::new(), |k| k)
            },
            each,
        )?;
        let mut report = Report::default();
        for (name, n) in prep.named() {
            report.add(name, n);
        }
        report.add("fragments", fragments);
        report.add("bands", bands);
        report.add("band_rows", u64::from(b));
        report.add("stripe_rows", u64::from(stripe));
        report.add("depth_buffer_bytes", depth_buffer_bytes);
        Ok(report)
    }
}

impl HiddenSurface for ScanlineZBuffer {
    fn name(&self) -> &'static str {
        "scanline-zbuffer"
    }

    fn domain(&self) -> Domain {
        Domain::ANY
    }

    /// The whole visible set, assembled from the bands (for comparison; the streaming use is
    /// [`ScanlineZBuffer::render_bands`]).
    fn render(&self, view: &View<'_>) -> Rendered {
        let (w, h) = (view.width(), view.height());
        let n = w as usize * h as usize;
        let mut ids = Vec::with_capacity(n);
        let mut depth = Vec::with_capacity(n);
        let mut tris = Vec::with_capacity(n);
        let report = self
            .render_bands(view, |_, band| {
                ids.extend_from_slice(band.ids().as_slice());
                depth.extend_from_slice(band.depth().as_slice());
                if let Some(t) = band.triangles() {
                    tris.extend_from_slice(t.as_slice());
                }
                Ok::<(), std::convert::Infallible>(())
            })
            .unwrap_or_else(|e| match e {});
        let visible = VisibleSet::from_parts(
            raster_core::Buffer::from_vec(w, h, ids).expect("every band"),
            raster_core::Buffer::from_vec(w, h, depth).expect("every band"),
        )
        .and_then(|v| v.with_triangles(raster_core::Buffer::from_vec(w, h, tris)?))
        .expect("every band");
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    fn nz(b: u32) -> NonZeroU32 {
        NonZeroU32::new(b).expect("non-zero")
    }

    /// Bit-for-bit the z-buffer's visible set (ids, depths, triangles) on `shot`, at each
    /// band size, with one and with several bands in flight.
    fn check_same(name: &str, shot: &raster_core::Shot, bands: &[u32]) {
        let view = shot.view().expect("view");
        let z = ZBuffer::default().render(&view);
        for &b in bands {
            for in_flight in [1, 3] {
                let m = ScanlineZBuffer {
                    band: nz(b),
                    in_flight: NonZeroUsize::new(in_flight),
                    cull_backfaces: true,
                };
                let s = m.render(&view);
                assert!(
                    s.visible == z.visible,
                    "{name}: band {b}, {in_flight} in flight differs from the z-buffer"
                );
                assert_eq!(
                    s.report.get("fragments"),
                    z.report.get("fragments"),
                    "band {b}"
                );
            }
        }
    }

    #[test]
    fn equals_the_zbuffer_on_the_testkit_suite() {
        for case in testkit::scenes::suite(61, 47) {
            check_same(&case.name, &case.shot, &[1, 5, 32, 47]);
        }
    }

    #[test]
    fn equals_the_zbuffer_on_a_dense_mesh() {
        // Band sizes that do not divide the height (97), 1, and one taller than the image.
        let spot = testkit::scenes::embedded("spot", 128, 97).expect("embedded");
        check_same("spot", &spot, &[1, 7, 16, 33, 200]);
        let stack = testkit::scenes::dense_triangles(7, 200, 90, 101);
        check_same("dense-triangles", &stack, &[1, 3, 32, 64]);
    }

    #[test]
    fn the_depth_buffer_is_one_band_per_band_in_flight() {
        let shot = testkit::scenes::cornell_box(200, 300);
        let view = shot.view().expect("view");
        for (b, k) in [(1u32, 1usize), (16, 1), (16, 2), (32, 4)] {
            let m = ScanlineZBuffer {
                band: nz(b),
                in_flight: NonZeroUsize::new(k),
                cull_backfaces: true,
            };
            let mut rows = 0;
            let report = m
                .render_bands(&view, |y0, band| {
                    assert_eq!(y0, rows, "bands in order");
                    assert_eq!(band.width(), 200);
                    assert!(band.height() <= b);
                    rows += band.height();
                    Ok::<(), ()>(())
                })
                .expect("no error");
            assert_eq!(rows, 300);
            let bytes = report.get("depth_buffer_bytes").expect("counted");
            // f64 per pixel of a band, one buffer per band in flight: O(width x B), far
            // under the frame's 200 x 300 x 8 bytes.
            assert_eq!(bytes, 200 * u64::from(b) * 8 * k as u64, "band {b}, {k}");
            assert_eq!(report.get("bands"), Some(u64::from(300u32.div_ceil(b))));
        }
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        // The default keeps one band in flight per thread: 1, 2 and 8 bands at a time.
        let shot = testkit::scenes::embedded("spot", 70, 83).expect("embedded");
        let view = shot.view().expect("view");
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| ScanlineZBuffer::with_band(nz(4)).render(&view))
        };
        let one = run(1);
        assert_eq!(one.report.get("depth_buffer_bytes"), Some(70 * 4 * 8));
        for t in [2, 8] {
            let r = run(t);
            assert!(r.visible == one.visible, "{t} threads");
            assert_eq!(r.report.get("fragments"), one.report.get("fragments"));
            assert_eq!(
                r.report.get("depth_buffer_bytes"),
                Some(70 * 4 * 8 * t as u64)
            );
        }
    }

    #[test]
    fn an_error_of_the_consumer_stops_the_bands() {
        let shot = testkit::scenes::cornell_box(32, 64);
        let view = shot.view().expect("view");
        let m = ScanlineZBuffer {
            band: nz(8),
            in_flight: NonZeroUsize::new(1),
            cull_backfaces: true,
        };
        let mut seen = 0;
        let r = m.render_bands(&view, |y0, _| {
            seen += 1;
            if y0 >= 16 { Err(y0) } else { Ok(()) }
        });
        assert_eq!(r, Err(16));
        assert_eq!(seen, 3);
    }
}
