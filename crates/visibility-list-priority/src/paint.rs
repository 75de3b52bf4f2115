//! The two painting strategies of list-priority methods (Newman and Sproull 1979, after the
//! painter's algorithm of Newell, Newell and Sancha 1972): back to front, every polygon
//! written over what is there, and front to back with a 1-bit mask buffer, a pixel written
//! only while its bit is clear.
//!
//! Both fill the view's clipped screen polygons with the z-buffer's rules (pixel centres,
//! top-left rule, 14 sub-pixel bits: [`RasterPolygon`]), so an exact priority order gives the
//! z-buffer's visible set, and both give the same visible set for any order (the last
//! polygon written back to front is the first one front to back). The nearness written is the
//! polygon's own plane at the pixel centre; a pixel where that lies outside the view's depth
//! range (rounding at the near and far planes) is left to the polygons behind, as the z-buffer
//! does. Work is split into bands of rows, each band painting the polygons that reach it in
//! list order, so the result does not depend on the thread count. Cost: O(n) to set up n
//! polygons plus one write (back to front) or one mask test (front to back) per covered
//! pixel centre; front to back stops a band as soon as its mask is full.

use rayon::prelude::*;

use raster_core::bands::{BAND, Bins, render_face_bands};
use raster_core::{MaskBuffer, RasterPolygon, ScreenPolygon, View, VisibleSet};

/// How a priority order is painted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Paint {
    /// The painter's algorithm: farthest first, each polygon over what is there (overdraw).
    BackToFront,
    /// Nearest first into a 1-bit mask: each pixel written once, while its bit is clear.
    #[default]
    FrontToBack,
}

impl Paint {
    /// Both strategies.
    pub const ALL: [Paint; 2] = [Paint::BackToFront, Paint::FrontToBack];

    /// Stable name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Paint::BackToFront => "back-to-front",
            Paint::FrontToBack => "front-to-back",
        }
    }
}

raster_core::counters! {
    /// Counters of one painting.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
    pub struct PaintCounts {
        /// Polygons painted (set up for scan conversion).
        pub polygons: u64,
        /// Pixel writes.
        pub pixels_written: u64,
        /// Writes over a pixel already written (back to front; 0 front to back).
        pub overdraw: u64,
        /// Mask bits tested (front to back; 0 back to front).
        pub mask_tests: u64,
        /// Bands whose mask filled before their last polygon (front to back).
        pub bands_full: u64,
    }
}

impl PaintCounts {
    /// Adds the counters to `report`.
    pub fn report(&self, report: &mut raster_core::Report) {
        report.add("polygons_painted", self.polygons);
        report.add("pixels_written", self.pixels_written);
        report.add("overdraw", self.overdraw);
        report.add("mask_tests", self.mask_tests);
        report.add("bands_full", self.bands_full);
    }
}

/// Paints `polygons`, given in priority order from back (index 0, farthest) to front, with
/// `strategy`.
#[must_use]
pub fn paint(
    view: &View<'_>,
    polygons: &[ScreenPolygon],
    strategy: Paint,
) -> (VisibleSet, PaintCounts) {
    let (w, h) = (view.width(), view.height());
    let fills: Vec<RasterPolygon> = polygons
        .par_iter()
        .filter_map(|p| RasterPolygon::from_screen(p, w, h))
        .collect();
    paint_raster(view, &fills, strategy)
}

/// [`paint`] for polygons already set up for scan conversion, back (index 0) to front.
#[must_use]
pub fn paint_raster(
    view: &View<'_>,
    fills: &[RasterPolygon],
    strategy: Paint,
) -> (VisibleSet, PaintCounts) {
    let h = view.height();
    let bins = Bins::from_rows(fills.iter().map(|r| (r.bbox[1], r.bbox[3])), h);
    let (kmin, kmax) = view.nearness_range();
    let (visible, mut c) = render_face_bands(view, |b, out| {
        let mut c = PaintCounts::default();
        let y_lo = out.y0;
        let y_hi = (y_lo + BAND).min(h);
        let list = bins.band(b);
        match strategy {
            Paint::BackToFront => {
                let mut written = vec![false; out.triangle.len()];
                for &i in list {
                    let r = &fills[i as usize];
                    r.for_each_pixel(y_lo, y_hi, |x, y| {
                        let k = r.nearness.at_centre(x, y);
                        if k >= kmin && k <= kmax {
                            let p = ((y - y_lo) * out.width + x) as usize;
                            c.pixels_written += 1;
                            c.overdraw += u64::from(written[p]);
                            written[p] = true;
                            out.put(x, y, r.face, k);
                        }
                    });
                }
            }
            Paint::FrontToBack => {
                let mut mask = MaskBuffer::new(out.width, y_hi - y_lo);
                for (n, &i) in list.iter().rev().enumerate() {
                    if mask.is_full() {
                        c.bands_full += u64::from(n < list.len());
                        break;
                    }
                    let r = &fills[i as usize];
                    r.for_each_pixel(y_lo, y_hi, |x, y| {
                        let k = r.nearness.at_centre(x, y);
                        if k >= kmin && k <= kmax {
                            c.mask_tests += 1;
                            if mask.test_and_set(x, y - y_lo) {
                                c.pixels_written += 1;
                                out.put(x, y, r.face, k);
                            }
                        }
                    });
                }
            }
        }
        c
    });
    c.polygons = fills.len() as u64;
    (visible, c)
}
