//! The scanline algorithm (Wylie, Romney, Evans and Erdahl 1967; Bouknight 1970; Watkins
//! 1970): the seed's extension of the Y-X algorithm to hidden surfaces, one scanline at a
//! time.
//!
//! The polygon table is the view's clipped, set-up screen triangles ([`View::raster_triangles`],
//! the z-buffer's own), each with its nearness plane; the edge table is their rows, binned
//! into bands of rows; for each scanline the active triangles give their exact runs of
//! covered pixel centres ([`raster_core::RasterTriangle::row_span`], the same pixel-centre,
//! top-left and snapping rules as the z-buffer, edge coherence from row to row in the edge
//! functions), and the run ends are sorted into spans over which the active polygon set is
//! constant. Depth is compared only where that set changes, at a span's first pixel, and
//! where two polygons interpenetrate inside a span: the nearness of each plane is affine
//! along the scanline, so the pixel where another plane overtakes the nearest is found from
//! the two lines' crossing and then settled by evaluating both at the pixel centres there,
//! exactly as the z-buffer compares them (a penetration split). Ties: equal nearness keeps the
//! smaller triangle index, as the z-buffer does, so the two give the same visible set bit for
//! bit; a nearness outside `[near, far]` (a rounding at the clip edges) is rejected per pixel.
//! Degenerate input: triangles with no centre inside never enter a span. Cost O(e log e)
//! per scanline for e active runs, plus O(p) per span for p polygons in it; in parallel over
//! bands of scanlines.

use raster_core::{HiddenSurface, RasterTriangle, Rendered, Report, View};

use raster_core::bands::{BAND, BandOut, Bins, render_bands};

/// The scanline method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Scanline;

raster_core::counters! {
    /// Counters of one band, summed.
    #[derive(Debug, Clone, Copy, Default)]
    struct Counts {
        spans: u64,
        comparisons: u64,
        splits: u64,
        runs: u64,
    }
}

impl HiddenSurface for Scanline {
    fn name(&self) -> &'static str {
        "scanline"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let h = view.height();
        let (tris, prep) = view.raster_triangles();
        let bins = Bins::new(&tris, h);
        let range = view.nearness_range();
        let (visible, c) = render_bands(view, |b, out| {
            let mut c = Counts::default();
            // Run ends packed as x << 32 | tag, so they sort as plain integers.
            let mut events: Vec<u64> = Vec::new();
            let mut active: Vec<u32> = Vec::new();
            let y_hi = (out.y0 + BAND).min(h);
            // The band's edge table: its triangles by first row; the active triangle list
            // gains them as their first row comes and drops them after their last.
            let mut table: Vec<u32> = bins.band(b).to_vec();
            table.sort_by_key(|&i| tris[i as usize].bbox[1]);
            let mut next = 0;
            let mut live: Vec<u32> = Vec::new();
            for y in out.y0..y_hi {
                while next < table.len() && tris[table[next] as usize].bbox[1] <= y {
                    live.push(table[next]);
                    next += 1;
                }
                live.retain(|&i| tris[i as usize].bbox[3] >= y);
                // The runs of this scanline: (first pixel, triangle) and (past last, triangle
                // | END).
                events.clear();
                for &i in &live {
                    if let Some((a, z)) = tris[i as usize].row_span(y) {
                        events.push(u64::from(a) << 32 | u64::from(i));
                        events.push(u64::from(z + 1) << 32 | u64::from(i | END));
                        c.runs += 1;
                    }
                }
                events.sort_unstable();
                active.clear();
                let mut e = 0;
                let at = |e: u64| (e >> 32) as u32;
                while e < events.len() {
                    let x = at(events[e]);
                    while e < events.len() && at(events[e]) == x {
                        let tag = events[e] as u32;
                        if tag & END != 0 {
                            let i = tag & !END;
                            let k = active.iter().position(|&a| a == i).expect("active");
                            active.swap_remove(k);
                        } else {
                            active.push(tag);
                        }
                        e += 1;
                    }
                    if active.is_empty() || e == events.len() {
                        continue;
                    }
                    let end = at(events[e]) - 1;
                    c.spans += 1;
                    resolve_span(&tris, &active, x, end, y, range, out, &mut c);
                }
            }
            c
        });
        let mut report = Report::default();
        report.add("triangles", prep.triangles);
        report.add("raster_triangles", prep.raster_triangles);
        report.add("runs", c.runs);
        report.add("spans", c.spans);
        report.add("depth_comparisons", c.comparisons);
        report.add("penetration_splits", c.splits);
        Rendered { visible, report }
    }
}

/// Marks the end event of a run (triangle indices stay below 2^31).
const END: u32 = 1 << 31;

/// True when triangle `a` is nearer than `b` at a pixel, by nearness `ka`, `kb` (ties: the
/// smaller scene triangle index).
#[inline]
fn beats(ka: f64, a: &RasterTriangle, kb: f64, b: &RasterTriangle) -> bool {
    ka > kb || (ka == kb && a.triangle < b.triangle)
}

/// Fills pixels `x0..=x1` of scanline `y`, where the triangles `set` (indices into `tris`)
/// are the active ones, with the nearest at each centre.
#[allow(clippy::too_many_arguments)]
fn resolve_span(
    tris: &[RasterTriangle],
    set: &[u32],
    x0: u32,
    x1: u32,
    y: u32,
    (kmin, kmax): (f64, f64),
    out: &mut BandOut<'_>,
    c: &mut Counts,
) {
    let in_range = |k: f64| k >= kmin && k <= kmax;
    // The nearest at pixel x among those whose nearness there is in range.
    let nearest_at = |x: u32, c: &mut Counts| -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for &i in set {
            let t = &tris[i as usize];
            let k = t.nearness.at_centre(x, y);
            c.comparisons += 1;
            if in_range(k) && best.is_none_or(|(b, kb)| beats(k, t, kb, &tris[b as usize])) {
                best = Some((i, k));
            }
        }
        best
    };
    if set.len() == 1 {
        let t = &tris[set[0] as usize];
        for x in x0..=x1 {
            let k = t.nearness.at_centre(x, y);
            if in_range(k) {
                out.put(x, y, t.triangle, k);
            }
        }
        return;
    }
    let mut x = x0;
    while x <= x1 {
        let Some((b, _)) = nearest_at(x, c) else {
            x += 1;
            continue;
        };
        let tb = &tris[b as usize];
        // The first pixel after x where another plane overtakes b's: from the crossing of
        // the two lines along the scanline, settled at the centres.
        let mut next = x1 + 1;
        for &i in set {
            if i == b {
                continue;
            }
            let t = &tris[i as usize];
            let slope = t.nearness.a - tb.nearness.a;
            if slope.is_nan() || slope <= 0.0 {
                continue; // never gains on b to the right
            }
            let at = |x: u32| t.nearness.at_centre(x, y) - tb.nearness.at_centre(x, y);
            // at(x) <= 0 (b is nearest at x); at(x*) = 0 at x* = x + 0.5 - at(x) / slope.
            let guess = f64::from(x) + (-at(x) / slope).ceil();
            let mut p = if guess.is_finite() {
                guess.clamp(f64::from(x + 1), f64::from(next)) as u32
            } else {
                next
            };
            let wins = |p: u32, c: &mut Counts| {
                c.comparisons += 1;
                beats(
                    t.nearness.at_centre(p, y),
                    t,
                    tb.nearness.at_centre(p, y),
                    tb,
                )
            };
            while p > x + 1 && wins(p - 1, c) {
                p -= 1;
            }
            while p < next && !wins(p, c) {
                p += 1;
            }
            next = next.min(p);
        }
        // b from x up to the switch (its nearness checked against [near, far] per pixel).
        let end = next.min(x1 + 1);
        for px in x..end {
            let k = tb.nearness.at_centre(px, y);
            if in_range(k) {
                out.put(px, y, tb.triangle, k);
            } else if let Some((i, k)) = nearest_at(px, c) {
                out.put(px, y, tris[i as usize].triangle, k);
            }
        }
        if end <= x1 {
            c.splits += 1;
        }
        x = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    #[test]
    fn equals_the_zbuffer_bit_for_bit() {
        for case in testkit::scenes::suite(80, 64) {
            let view = case.shot.view().unwrap();
            let z = ZBuffer {
                cull_backfaces: false,
                ..ZBuffer::default()
            }
            .render(&view);
            let s = Scanline.render(&view);
            assert_eq!(s.visible, z.visible, "{}", case.name);
        }
    }

    #[test]
    fn interpenetrating_faces_split_spans() {
        let shot = testkit::scenes::interpenetrating_boxes(2, 96, 96);
        let view = shot.view().unwrap();
        let r = Scanline.render(&view);
        assert!(
            r.report.get("penetration_splits").unwrap() > 0,
            "{}",
            r.report
        );
        assert!(r.report.get("spans").unwrap() > 0);
    }
}
