//! Warnock's area subdivision (Warnock 1969; the classification of Sutherland, Sproull and
//! Schumacker 1974): a quadtree over the image, each area examined against the polygons that
//! reach it, split into four until it is simple enough to draw.
//!
//! The polygons are the view's clipped, set-up screen triangles ([`View::raster_triangles`]),
//! and every test is made on pixel centres, exactly, with their edge functions: against an
//! area (a rectangle of pixel centres) a triangle is surrounding (it covers every centre),
//! disjoint (an edge leaves all four corner centres outside, or its box misses), or
//! intersecting or contained (anything else). The seed's cases: no polygon left — background;
//! one polygon, intersecting or contained — background, then that polygon's centres; one
//! polygon, surrounding — the area is that polygon; a surrounding polygon in front of every
//! other one over the whole area — the area is that polygon. "In front" is decided robustly:
//! nearness is affine over the image, so the other plane is behind over the whole rectangle
//! when it is behind at its four corner centres by more than the rounding bound of the two
//! evaluations; when planes cross inside the area, or come too close to tell, the area is
//! split. Otherwise the area is split down to one pixel, where the pixel centre decides: the
//! nearest triangle there, ties to the smaller triangle index, nearness outside `[near,
//! far]` rejected, exactly as the z-buffer decides, so the two give the same visible set bit
//! for bit. A one-pixel area is decided so at once from its parent's list, without
//! classifying it first (every case above would give the same winner there; `pixel_leaves`
//! counts them). The image is cut into 64 x 64 tiles done in parallel. Cost O(p log A) expected
//! for p polygons over an area A of pixels (each polygon is examined in the areas it
//! reaches, a few per level), O(p A) worst case; the counters give the areas visited at each
//! level. Degenerate input: triangles with no centre inside are disjoint from every area.
//!
//! With `subpixel` levels, [`Warnock::coverage`] also runs the subdivision on a grid
//! `2^subpixel` times finer and reports, per pixel, the fraction of the finer centres that
//! see the pixel's own face: the coverage an antialiased image would weight it by.
//! [`Warnock::antialias`] makes that image, the seed's antialiasing by subdivision below the
//! pixel: the subdivision carried on to `2^level` times finer (only areas still complex at
//! pixel size divide further; simple ones are drawn whole), the finer visible set shaded,
//! and each pixel the mean of its sub-pixels, so every face it sees is weighted by the
//! fraction of sub-pixel centres it covers (within `5 / (8 * 2^level)` of its exact area
//! where one edge crosses the pixel, tested against polygon clipping).

use raster_core::{
    BACKGROUND, Buffer, Framebuffer, HiddenSurface, RasterTriangle, RectCover, Rendered, Report,
    View,
};

use raster_core::bands::{BandOut, render_bands_of};

/// Side of the square tiles done in parallel (a power of two).
const TILE: u32 = 64;
/// Deepest quadtree level counted separately.
const LEVELS: usize = 16;

/// Warnock's area subdivision.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Warnock {
    /// Sub-pixel levels of [`Warnock::coverage`] (0: none).
    pub subpixel: u32,
}

raster_core::counters! {
    #[derive(Debug, Clone, Copy, Default)]
    struct Counts {
        areas: [u64; LEVELS],
        filled: u64,
        pixel_leaves: u64,
    }
}

/// The recursion's fixed inputs.
struct Ctx<'a> {
    tris: &'a [RasterTriangle],
    range: (f64, f64),
}

impl Ctx<'_> {
    #[inline]
    fn in_range(&self, k: f64) -> bool {
        k >= self.range.0 && k <= self.range.1
    }

    /// The nearest of `list` at the centre of `(x, y)`, as the z-buffer decides it.
    fn nearest_at(&self, list: &[u32], x: u32, y: u32) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for &i in list {
            let t = &self.tris[i as usize];
            if t.cover_rect(x, y, x, y) != RectCover::All {
                continue;
            }
            let k = t.nearness.at_centre(x, y);
            if self.in_range(k)
                && best.is_none_or(|(b, kb)| {
                    k > kb || (k == kb && t.triangle < self.tris[b as usize].triangle)
                })
            {
                best = Some((i, k));
            }
        }
        best
    }

    /// Writes triangle `i` at every centre of the area it covers (its nearness checked per
    /// pixel; where out of range, the nearest of `list` there instead).
    #[allow(clippy::too_many_arguments)]
    fn draw(&self, i: u32, list: &[u32], area: [u32; 4], out: &mut BandOut<'_>) {
        let t = &self.tris[i as usize];
        let [x0, y0, x1, y1] = area;
        for y in y0..=y1 {
            let Some((a, b)) = t.row_span(y) else {
                continue;
            };
            for x in a.max(x0)..=b.min(x1) {
                let k = t.nearness.at_centre(x, y);
                if self.in_range(k) {
                    out.put(x, y, t.triangle, k);
                } else if let Some((j, k)) = self.nearest_at(list, x, y) {
                    out.put(x, y, self.tris[j as usize].triangle, k);
                }
            }
        }
    }

    /// True when `s` (surrounding the area) is nearer than `t` at every centre of it,
    /// with the rounding of both evaluations to spare.
    fn in_front(&self, s: &RasterTriangle, t: &RasterTriangle, area: [u32; 4]) -> bool {
        let [x0, y0, x1, y1] = area;
        [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
            .iter()
            .all(|&(x, y)| {
                let (ks, kt) = (s.nearness.at_centre(x, y), t.nearness.at_centre(x, y));
                ks - kt > raster_core::polygon::gamma(8) * (ks.abs() + kt.abs())
            })
    }

    /// Subdivides `area`, whose parent's list is `arena[parent.0..parent.1]`: the lists of
    /// the areas being divided are stacked in `arena` (one allocation per band, none per
    /// area), each child's list pushed above its parent's and dropped when it is done.
    #[allow(clippy::too_many_arguments)]
    fn subdivide(
        &self,
        parent: (usize, usize),
        area: [u32; 4],
        level: usize,
        arena: &mut Vec<u32>,
        out: &mut BandOut<'_>,
        c: &mut Counts,
    ) {
        c.areas[level.min(LEVELS - 1)] += 1;
        let [x0, y0, x1, y1] = area;
        if x0 == x1 && y0 == y1 {
            // One pixel: its centre decides, among the parent's list (what covers the
            // centre, nearest in range; the same winner as classifying the pixel first,
            // since a surrounder drawn whole is the nearest there and one polygon is drawn
            // only where in range).
            if let Some((i, k)) = self.nearest_at(&arena[parent.0..parent.1], x0, y0) {
                c.pixel_leaves += 1;
                out.put(x0, y0, self.tris[i as usize].triangle, k);
            }
            return;
        }
        // Classify: keep what reaches the area, note what surrounds it.
        let base = arena.len();
        let mut surrounding: Option<u32> = None;
        let mut n_surround = 0;
        for j in parent.0..parent.1 {
            let i = arena[j];
            match self.tris[i as usize].cover_rect(x0, y0, x1, y1) {
                RectCover::None => {}
                cover => {
                    if cover == RectCover::All {
                        n_surround += 1;
                        // The candidate: the nearest surrounding one at the area's first centre.
                        let t = &self.tris[i as usize];
                        let k = t.nearness.at_centre(x0, y0);
                        if surrounding.is_none_or(|s| {
                            let ts = &self.tris[s as usize];
                            let ks = ts.nearness.at_centre(x0, y0);
                            k > ks || (k == ks && t.triangle < ts.triangle)
                        }) {
                            surrounding = Some(i);
                        }
                    }
                    arena.push(i);
                }
            }
        }
        let list_len = arena.len() - base;
        let done = match list_len {
            0 => true,
            1 => {
                let i = arena[base];
                self.draw(i, &arena[base..], area, out);
                true
            }
            _ => match surrounding {
                Some(s) if n_surround >= 1 => {
                    let ts = &self.tris[s as usize];
                    let front = arena[base..]
                        .iter()
                        .all(|&i| i == s || self.in_front(ts, &self.tris[i as usize], area));
                    if front {
                        self.draw(s, &arena[base..], area, out);
                    }
                    front
                }
                _ => false,
            },
        };
        if done {
            if list_len > 0 {
                c.filled += 1;
            }
            arena.truncate(base);
            return;
        }
        let (mx, my) = ((x0 + x1) / 2, (y0 + y1) / 2);
        let list = (base, arena.len());
        for (a, b) in [(y0, my), (my + 1, y1)] {
            if a > b {
                continue;
            }
            for (l, r) in [(x0, mx), (mx + 1, x1)] {
                if l > r {
                    continue;
                }
                self.subdivide(list, [l, a, r, b], level + 1, arena, out, c);
            }
        }
        arena.truncate(base);
    }
}

impl Warnock {
    fn run(view: &View<'_>) -> (raster_core::VisibleSet, Counts, raster_core::PrepareReport) {
        let (w, h) = (view.width(), view.height());
        let (tris, prep) = view.raster_triangles();
        let ctx = Ctx {
            tris: &tris,
            range: view.nearness_range(),
        };
        // Triangles by tile row, in scene order.
        let rows = h.div_ceil(TILE) as usize;
        let mut by_row: Vec<Vec<u32>> = vec![Vec::new(); rows];
        for (i, t) in tris.iter().enumerate() {
            for r in (t.bbox[1] / TILE)..=(t.bbox[3] / TILE) {
                by_row[r as usize].push(i as u32);
            }
        }
        let (visible, c) = render_bands_of(view, TILE, |b, out| {
            let mut c = Counts::default();
            let mut arena = Vec::new();
            let y0 = b as u32 * TILE;
            let y1 = (y0 + TILE).min(h) - 1;
            for x0 in (0..w).step_by(TILE as usize) {
                let x1 = (x0 + TILE).min(w) - 1;
                arena.clear();
                arena.extend(by_row[b].iter().copied().filter(|&i| {
                    let bb = tris[i as usize].bbox;
                    bb[0] <= x1 && bb[2] >= x0
                }));
                let list = (0, arena.len());
                ctx.subdivide(list, [x0, y0, x1, y1], 0, &mut arena, out, &mut c);
            }
            c
        });
        (visible, c, prep)
    }

    /// Per pixel, the fraction of the centres of a grid `2^subpixel` times finer, over the
    /// pixel, that see the face `visible` has at the pixel (0 where it is BACKGROUND): the
    /// area coverage of the pixel's face, estimated by Warnock's subdivision at the finer
    /// level. None when the finer image would exceed the size caps.
    #[must_use]
    pub fn coverage(
        &self,
        view: &View<'_>,
        visible: &raster_core::VisibleSet,
    ) -> Option<Buffer<f32>> {
        let s = 1u32 << self.subpixel;
        let (w, h) = (view.width(), view.height());
        let fine_view = View::new(
            view.scene(),
            view.camera(),
            w.checked_mul(s)?,
            h.checked_mul(s)?,
        )
        .ok()?;
        let (fine, _, _) = Self::run(&fine_view);
        Some(Buffer::par_from_fn(w, h, |x, y| {
            let id = visible.ids().get(x, y);
            if id == BACKGROUND {
                return 0.0;
            }
            let mut n = 0u32;
            for fy in 0..s {
                for fx in 0..s {
                    n += u32::from(fine.ids().get(x * s + fx, y * s + fy) == id);
                }
            }
            n as f32 / (s * s) as f32
        }))
    }
}

/// The finest sub-pixel level [`Warnock::antialias`] takes (16 x 16 samples a pixel).
pub const MAX_ANTIALIAS_LEVEL: u32 = 4;

impl Warnock {
    /// An antialiased image of `view` by subdivision below the pixel: Warnock's subdivision
    /// run on the grid `2^level` times finer (areas still complex at pixel size go on
    /// dividing down to the sub-pixel level, simple ones are drawn whole), the finer visible
    /// set shaded by `shade`, and each pixel the mean of its `4^level` sub-pixels: every
    /// visible face weighted by the fraction of the pixel's sub-pixel centres it covers,
    /// within `5 / (8 * 2^level)` of the exact area where one edge crosses the pixel (the
    /// coverage test). None for a level of 0 or above [`MAX_ANTIALIAS_LEVEL`], or when the
    /// finer image would pass the size caps. Cost: the subdivision of the finer image, about
    /// `2^level` times the areas along the edges, plus `4^level` shadings per pixel.
    #[must_use]
    pub fn antialias(
        view: &View<'_>,
        level: u32,
        shade: impl Fn(&View<'_>, &raster_core::VisibleSet) -> Buffer<[f32; 3]>,
    ) -> Option<(Buffer<[f32; 3]>, Report)> {
        if level == 0 || level > MAX_ANTIALIAS_LEVEL {
            return None;
        }
        let s = 1u32 << level;
        let (w, h) = (view.width(), view.height());
        let fine_view = View::new(
            view.scene(),
            view.camera(),
            w.checked_mul(s)?,
            h.checked_mul(s)?,
        )
        .ok()?;
        let fine = Warnock::default().render(&fine_view);
        let img = shade(&fine_view, &fine.visible);
        let n = (s * s) as f32;
        let out = Buffer::par_from_fn(w, h, |x, y| {
            let mut sum = [0.0f32; 3];
            for fy in 0..s {
                for fx in 0..s {
                    let c = img.get(x * s + fx, y * s + fy);
                    for k in 0..3 {
                        sum[k] += c[k];
                    }
                }
            }
            sum.map(|v| v / n)
        });
        let mut report = fine.report;
        report.add("antialias_level", u64::from(level));
        Some((out, report))
    }
}

impl HiddenSurface for Warnock {
    fn name(&self) -> &'static str {
        "warnock"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (visible, c, prep) = Self::run(view);
        let mut report = Report::default();
        report.add("raster_triangles", prep.raster_triangles);
        const NAMES: [&str; LEVELS] = [
            "areas_level_0",
            "areas_level_1",
            "areas_level_2",
            "areas_level_3",
            "areas_level_4",
            "areas_level_5",
            "areas_level_6",
            "areas_level_7",
            "areas_level_8",
            "areas_level_9",
            "areas_level_10",
            "areas_level_11",
            "areas_level_12",
            "areas_level_13",
            "areas_level_14",
            "areas_level_15_and_deeper",
        ];
        for (i, &n) in c.areas.iter().enumerate() {
            if n > 0 {
                report.add(NAMES[i], n);
            }
        }
        report.add("areas_drawn_whole", c.filled);
        report.add("pixel_leaves", c.pixel_leaves);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    #[test]
    fn equals_the_zbuffer_bit_for_bit() {
        for case in testkit::scenes::suite(90, 70) {
            let view = case.shot.view().unwrap();
            let z = ZBuffer {
                cull_backfaces: false,
                ..ZBuffer::default()
            }
            .render(&view);
            let r = Warnock::default().render(&view);
            assert_eq!(r.visible, z.visible, "{}", case.name);
            // Level 0 is the tiles, one root area each; every level has at most four
            // children per area of the level above.
            let tiles = u64::from(view.width().div_ceil(TILE) * view.height().div_ceil(TILE));
            let level = |k: usize| {
                let name = if k + 1 < LEVELS {
                    format!("areas_level_{k}")
                } else {
                    format!("areas_level_{k}_and_deeper")
                };
                r.report.get(&name).unwrap_or(0)
            };
            assert_eq!(level(0), tiles, "{}", case.name);
            for k in 1..LEVELS - 1 {
                assert!(level(k) <= 4 * level(k - 1), "{}: level {k}", case.name);
            }
        }
    }

    #[test]
    fn coverage_is_one_inside_faces_and_fractional_at_their_edges() {
        let shot = testkit::scenes::cornell_box(48, 48);
        let view = shot.view().unwrap();
        let w = Warnock { subpixel: 2 };
        let vis = w.render(&view).visible;
        let cov = w.coverage(&view, &vis).unwrap();
        let (mut ones, mut partial) = (0, 0);
        for &c in cov.as_slice() {
            assert!((0.0..=1.0).contains(&c));
            if c == 1.0 {
                ones += 1;
            } else if c > 0.0 {
                partial += 1;
            }
        }
        assert!(ones > 1000 && partial > 50, "{ones} {partial}");
    }

    /// The area of the part of the polygon `poly` (pixel coordinates) inside the pixel
    /// square `[x, x + 1] x [y, y + 1]`: Sutherland-Hodgman against its four sides, then the
    /// shoelace formula.
    fn area_in_pixel(poly: &[glam::DVec2], x: f64, y: f64) -> f64 {
        let mut pts = poly.to_vec();
        // Each side as (inside test, crossing).
        let sides: [(glam::DVec2, f64); 4] = [
            (glam::DVec2::X, x),
            (-glam::DVec2::X, -(x + 1.0)),
            (glam::DVec2::Y, y),
            (-glam::DVec2::Y, -(y + 1.0)),
        ];
        for (n, c) in sides {
            let d = |p: glam::DVec2| n.dot(p) - c;
            let mut out = Vec::new();
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                if d(a) >= 0.0 {
                    out.push(a);
                }
                if (d(a) >= 0.0) != (d(b) >= 0.0) {
                    out.push(a + (b - a) * (d(a) / (d(a) - d(b))));
                }
            }
            pts = out;
            if pts.is_empty() {
                return 0.0;
            }
        }
        let mut twice = 0.0;
        for k in 0..pts.len() {
            twice += pts[k].perp_dot(pts[(k + 1) % pts.len()]);
        }
        twice.abs() / 2.0
    }

    /// One triangle (pixel coordinates) before the background, in a 16 x 16 orthographic
    /// view where world units are pixels: the triangle and the shot.
    fn one_triangle() -> ([glam::DVec2; 3], raster_core::Shot) {
        use glam::{DVec2, DVec3, Vec3};
        let tri = [
            DVec2::new(2.3, 1.7),
            DVec2::new(13.6, 5.2),
            DVec2::new(5.1, 14.4),
        ];
        let mut b = raster_core::SceneBuilder::new();
        let m = b.material(raster_core::Material::default());
        let v = tri.map(|p| b.position(Vec3::new((p.x - 8.0) as f32, (8.0 - p.y) as f32, -5.0)));
        b.face(&v, m);
        let shot = raster_core::Shot {
            scene: b.build().unwrap(),
            camera: raster_core::Camera::new(
                DVec3::ZERO,
                DVec3::NEG_Z,
                DVec3::Y,
                raster_core::Projection::Orthographic { height: 16.0 },
                0.1,
                100.0,
            )
            .unwrap(),
            width: 16,
            height: 16,
        };
        (tri, shot)
    }

    /// How many edges of `tri` cross pixel `(x, y)` (have a part inside its square).
    fn edges_crossing(tri: &[glam::DVec2; 3], x: f64, y: f64) -> usize {
        (0..3)
            .filter(|&i| {
                let (a, b) = (tri[i], tri[(i + 1) % 3]);
                let thin = [a, b, b + (b - a).perp() * 1e-9, a + (b - a).perp() * 1e-9];
                area_in_pixel(&thin, x, y) > 0.0
            })
            .count()
    }

    /// Coverage against the exact area. One triangle before the background, in an
    /// orthographic view where world units are pixels, `s = 2^subpixel` finer centres per
    /// pixel side. A pixel no edge crosses has coverage 1 exactly. A pixel one edge crosses:
    /// take the columns of finer centres (rows, if the edge is steeper than 45 degrees); in
    /// each column the edge crosses, the centres inside are those of an interval with one
    /// free end, at most half a centre spacing from its length at the column's middle,
    /// 1 / (2 s^2) of the pixel; and the column's exact area is that length times 1 / s
    /// unless the pixel's side bends the clipped edge inside the column, which moves its
    /// mean by at most a slope of 1 times 1 / (8 s). So |coverage - exact| is at most s times
    /// (1 / (2 s^2) + 1 / (8 s^2)), 5 / (8 s). A pixel k edges cross (near a corner): only
    /// the finer cells the edges pass through can be misjudged, at most 2 s - 1 per edge,
    /// each by its area 1 / s^2: k (2 s - 1) / s^2.
    #[test]
    fn coverage_is_the_exact_area_within_its_sampling_bound() {
        let (tri, shot) = one_triangle();
        let view = shot.view().unwrap();
        let w = Warnock { subpixel: 3 };
        let s = f64::from(1u32 << w.subpixel);
        let vis = w.render(&view).visible;
        let cov = w.coverage(&view, &vis).unwrap();
        let (mut inside, mut edge) = (0, 0);
        for y in 0..16u32 {
            for x in 0..16u32 {
                if vis.ids().get(x, y) == BACKGROUND {
                    assert_eq!(cov.get(x, y), 0.0);
                    continue;
                }
                let (fx, fy) = (f64::from(x), f64::from(y));
                let exact = area_in_pixel(&tri, fx, fy);
                // Edges that cross the pixel: the segment has a part inside the square.
                let k = edges_crossing(&tri, fx, fy);
                let c = f64::from(cov.get(x, y));
                if k == 0 {
                    assert_eq!(c, 1.0, "({x}, {y})");
                    inside += 1;
                } else {
                    let bound = if k == 1 {
                        5.0 / (8.0 * s)
                    } else {
                        k as f64 * (2.0 * s - 1.0) / (s * s)
                    };
                    assert!(
                        (c - exact).abs() <= bound,
                        "({x}, {y}): coverage {c}, exact {exact}, {k} edges"
                    );
                    edge += 1;
                }
            }
        }
        assert!(inside > 20 && edge > 20, "{inside} inside, {edge} at edges");
    }

    /// The antialiased image of a white triangle on black is its coverage: at every level,
    /// each pixel within the sampling bound of the exact area (as `coverage` is), exactly 1
    /// inside and 0 outside; out-of-range levels are refused.
    #[test]
    fn antialiasing_weights_each_face_by_the_area_it_covers() {
        let (tri, shot) = one_triangle();
        let view = shot.view().unwrap();
        let white = |v: &View<'_>, vis: &raster_core::VisibleSet| {
            Buffer::par_from_fn(v.width(), v.height(), |x, y| {
                if vis.ids().get(x, y) == BACKGROUND {
                    [0.0; 3]
                } else {
                    [1.0; 3]
                }
            })
        };
        assert!(Warnock::antialias(&view, 0, white).is_none());
        assert!(Warnock::antialias(&view, MAX_ANTIALIAS_LEVEL + 1, white).is_none());
        for level in 1..=3u32 {
            let s = f64::from(1u32 << level);
            let (img, report) = Warnock::antialias(&view, level, white).unwrap();
            assert_eq!(report.get("antialias_level"), Some(u64::from(level)));
            let mut partial = 0;
            for y in 0..16u32 {
                for x in 0..16u32 {
                    let c = f64::from(img.get(x, y)[0]);
                    let exact = area_in_pixel(&tri, f64::from(x), f64::from(y));
                    let k = edges_crossing(&tri, f64::from(x), f64::from(y));
                    let bound = match k {
                        0 => 0.0,
                        1 => 5.0 / (8.0 * s),
                        _ => k as f64 * (2.0 * s - 1.0) / (s * s),
                    };
                    assert!(
                        (c - exact).abs() <= bound + 1e-6,
                        "level {level} ({x}, {y}): {c} against {exact}, {k} edges"
                    );
                    partial += usize::from(c > 0.0 && c < 1.0);
                }
            }
            assert!(partial > 20, "level {level}: {partial} partial pixels");
        }
    }
}
