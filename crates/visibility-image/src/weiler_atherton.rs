//! Weiler–Atherton hidden-surface removal (Weiler and Atherton 1977, "Hidden surface
//! removal using polygon area sorting"): object precision, by polygon clipping.
//!
//! The polygons are the view's clipped screen polygons ([`View::screen_polygons`]: planar
//! convex faces whole, other faces as their triangles), each with its nearness plane and face
//! id, on the rasterizer's fixed-point grid. They are sorted by nearest depth; the front one
//! is the clip polygon, and every other polygon its box reaches is clipped against its
//! outline into an inside and an outside part ([`raster_core::Region::split_by`], exact
//! integer clipping of concave polygons with holes). An inside part behind the clip polygon
//! is removed; an inside part in front of it (the clip polygon was not in front after all:
//! cyclic overlap or interpenetration) stays in the list, and the clip polygon loses that
//! part of itself; an inside part whose plane crosses the clip polygon's is first split along
//! the line where the two planes meet. What is left of the clip polygon is visible: a
//! fragment. The next clip polygon is the nearest of what remains, until nothing remains (the
//! seed's recursion on the polygon in front, written as a worklist). Nearness is affine over
//! the image, so "behind over the whole part" is decided at the part's vertices, with the
//! rounding of the two evaluations to spare; closer than that is coplanar, and the smaller
//! source triangle wins, as in the z-buffer. The visible fragments, each with its face id, are
//! rasterized at pixel centres ([`raster_core::RasterPolygon`]) for the visible set, or
//! written as SVG (`cargo xtask render --svg`). Back faces are left out where that is exact
//! (closed, outward objects beyond the near plane, as the z-buffer does). Cost: O(n log n)
//! for the sort plus one clipping per pair of polygons whose boxes overlap, each O((m + k)
//! log m) for m edges and k crossings; a uniform grid of boxes finds the pairs. Ties and
//! degenerate input: fragments of zero area are dropped; crossing points are rounded to the
//! grid (a few 1/16384 pixel), so pixels whose centres lie that close to a fragment's edge are
//! ties.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::I64Vec2;
use raster_core::raster::unsnap;
use raster_core::{
    FillRule, HiddenSurface, RasterPolygon, Region, Rendered, Report, ScreenPlane, View,
};

use raster_core::bands::{BAND, Bins, render_face_bands};

/// Weiler–Atherton hidden-surface removal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WeilerAtherton;

/// A visible fragment: a region of the image (fixed point), the face seen there and its
/// nearness plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragment {
    /// Face id.
    pub face: u32,
    /// The region, on the grid of [`raster_core::raster::snap`].
    pub region: Region,
    /// Nearness over the image (larger is nearer).
    pub nearness: ScreenPlane,
}

impl Fragment {
    /// The contours in pixel coordinates.
    #[must_use]
    pub fn contours_px(&self) -> Vec<Vec<glam::DVec2>> {
        self.region
            .contours
            .iter()
            .map(|c| c.iter().map(|&p| unsnap(p)).collect())
            .collect()
    }
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Polygons at the start.
    pub polygons: u64,
    /// Clip polygons taken from the list.
    pub clip_polygons: u64,
    /// Polygons clipped against a clip polygon's outline.
    pub clips: u64,
    /// Inside parts removed as hidden.
    pub hidden: u64,
    /// Inside parts in front of their clip polygon (cyclic overlap).
    pub in_front: u64,
    /// Parts split where two planes cross.
    pub plane_splits: u64,
    /// Visible fragments.
    pub fragments: u64,
    /// Back faces left out.
    pub backfaces_culled: u64,
}

/// A polygon (or a part of one) in the worklist.
#[derive(Debug, Clone)]
struct Piece {
    region: Region,
    lo: I64Vec2,
    hi: I64Vec2,
    nearness: ScreenPlane,
    face: u32,
    // The source polygon's rank (scene order), for ties between coplanar pieces.
    rank: u32,
    // Largest nearness over the vertices: the sort key.
    nearest: f64,
}

impl Piece {
    fn new(region: Region, nearness: ScreenPlane, face: u32, rank: u32) -> Option<Piece> {
        if region.area2() == 0 {
            return None;
        }
        let (lo, hi) = region.bounds()?;
        let nearest = region
            .contours
            .iter()
            .flatten()
            .map(|&p| at(&nearness, p))
            .fold(f64::NEG_INFINITY, f64::max);
        Some(Piece {
            region,
            lo,
            hi,
            nearness,
            face,
            rank,
            nearest,
        })
    }
}

/// Nearness at a fixed-point point.
#[inline]
fn at(n: &ScreenPlane, p: I64Vec2) -> f64 {
    let q = unsnap(p);
    n.a * q.x + n.b * q.y + n.c
}

/// Where piece `q` stands against `p` over `q`'s region.
enum Standing {
    Behind,
    InFront,
    Crossing,
}

fn standing(q: &Piece, p: &Piece) -> Standing {
    let (mut plus, mut minus) = (false, false);
    for &v in q.region.contours.iter().flatten() {
        let (kq, kp) = (at(&q.nearness, v), at(&p.nearness, v));
        let d = kq - kp;
        let eps = raster_core::polygon::gamma(16) * (kq.abs() + kp.abs());
        if d > eps {
            plus = true;
        } else if d < -eps {
            minus = true;
        }
    }
    match (plus, minus) {
        (true, true) => Standing::Crossing,
        (true, false) => Standing::InFront,
        (false, true) => Standing::Behind,
        // Coplanar to within rounding: the smaller source wins, as in the z-buffer.
        (false, false) => {
            if q.rank < p.rank {
                Standing::InFront
            } else {
                Standing::Behind
            }
        }
    }
}

/// Heap entry: nearest first, then the smaller rank, then the older piece.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64, u32, u32);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0
            .total_cmp(&o.0)
            .then(o.1.cmp(&self.1))
            .then(o.2.cmp(&self.2))
    }
}

/// A uniform grid over the image of piece boxes, for finding the pieces a box reaches.
struct Grid {
    cell: i64,
    nx: i64,
    ny: i64,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(width: u32, height: u32, cell_px: u32) -> Self {
        let one = 1i64 << raster_core::SUBPIXEL_BITS;
        let cell = i64::from(cell_px) * one;
        let nx = i64::from(width.div_ceil(cell_px)) + 1;
        let ny = i64::from(height.div_ceil(cell_px)) + 1;
        Self {
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); (nx * ny) as usize],
        }
    }
    fn range(&self, lo: I64Vec2, hi: I64Vec2) -> (i64, i64, i64, i64) {
        let c = |v: i64, n: i64| v.div_euclid(self.cell).clamp(0, n - 1);
        (
            c(lo.x, self.nx),
            c(lo.y, self.ny),
            c(hi.x, self.nx),
            c(hi.y, self.ny),
        )
    }
    fn insert(&mut self, id: u32, lo: I64Vec2, hi: I64Vec2) {
        let (x0, y0, x1, y1) = self.range(lo, hi);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.cells[(y * self.nx + x) as usize].push(id);
            }
        }
    }
    fn query(&self, lo: I64Vec2, hi: I64Vec2, out: &mut Vec<u32>) {
        out.clear();
        let (x0, y0, x1, y1) = self.range(lo, hi);
        for y in y0..=y1 {
            for x in x0..=x1 {
                out.extend_from_slice(&self.cells[(y * self.nx + x) as usize]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

impl WeilerAtherton {
    /// The visible fragments of `view`, nearest clip polygon first, and the counters.
    ///
    /// # Panics
    /// Never: every clip polygon comes from the view's own planar polygons (an internal
    /// invariant).
    #[must_use]
    pub fn fragments(view: &View<'_>) -> (Vec<Fragment>, Counts) {
        let mut c = Counts::default();
        let cull = view.backface_cullable();
        let scene = view.scene();
        let mut pieces: Vec<Option<Piece>> = Vec::new();
        let mut scratch = raster_core::ClipScratch::default();
        for (rank, poly) in view.polygons().into_iter().enumerate() {
            let obj = scene.faces()[poly.face as usize].object as usize;
            // Back faces, where that is exact: by the polygon's own plane, as the z-buffer
            // decides it for each triangle.
            if cull.get(obj).copied().unwrap_or(false)
                && poly
                    .plane()
                    .is_some_and(|pl| view.is_back_facing(&pl.anchor))
            {
                c.backfaces_culled += 1;
                continue;
            }
            let Some(sp) = view.screen_polygon(&poly, &mut scratch) else {
                continue;
            };
            let contour: Vec<I64Vec2> = sp
                .screen
                .iter()
                .map(|&p| raster_core::raster::snap_point(p))
                .collect();
            if let Some(p) = Piece::new(
                Region::from_contour(contour),
                sp.nearness,
                sp.face,
                rank as u32,
            ) {
                pieces.push(Some(p));
            }
        }
        c.polygons = pieces.len() as u64;
        let mut grid = Grid::new(view.width(), view.height(), 16);
        let mut heap = BinaryHeap::new();
        for (i, p) in pieces.iter().enumerate() {
            let p = p.as_ref().expect("new");
            grid.insert(i as u32, p.lo, p.hi);
            heap.push(Key(p.nearest, p.rank, i as u32));
        }
        let one = 1i64 << raster_core::SUBPIXEL_BITS;
        let (blo, bhi) = (
            I64Vec2::splat(-one),
            I64Vec2::new(i64::from(view.width()) + 1, i64::from(view.height()) + 1) * one,
        );
        let mut out = Vec::new();
        let mut near = Vec::new();
        let add = |piece: Piece,
                   pieces: &mut Vec<Option<Piece>>,
                   grid: &mut Grid,
                   heap: &mut BinaryHeap<Key>| {
            let id = pieces.len() as u32;
            grid.insert(id, piece.lo, piece.hi);
            heap.push(Key(piece.nearest, piece.rank, id));
            pieces.push(Some(piece));
        };
        while let Some(Key(_, _, id)) = heap.pop() {
            let Some(p) = pieces[id as usize].take() else {
                continue; // replaced by its parts
            };
            c.clip_polygons += 1;
            let mut visible = p.region.clone();
            grid.query(p.lo, p.hi, &mut near);
            for &j in &near {
                let Some(q) = pieces[j as usize].as_ref() else {
                    continue;
                };
                if q.hi.x < p.lo.x || q.lo.x > p.hi.x || q.hi.y < p.lo.y || q.lo.y > p.hi.y {
                    continue;
                }
                c.clips += 1;
                let Ok((inside, outside)) = q.region.split_by(&p.region) else {
                    continue;
                };
                if inside.area2() == 0 {
                    continue; // only touching
                }
                let q = pieces[j as usize].take().expect("present");
                if let Some(o) = Piece::new(outside, q.nearness, q.face, q.rank) {
                    add(o, &mut pieces, &mut grid, &mut heap);
                }
                let Some(qi) = Piece::new(inside, q.nearness, q.face, q.rank) else {
                    continue;
                };
                let parts: Vec<(Piece, bool)> = match standing(&qi, &p) {
                    Standing::Behind => {
                        c.hidden += 1;
                        Vec::new()
                    }
                    Standing::InFront => vec![(qi, true)],
                    Standing::Crossing => {
                        // Split along the line where the planes meet: q nearer where
                        // (q - p) . (x, y, 1) > 0.
                        c.plane_splits += 1;
                        let (a, b, cc) = (
                            qi.nearness.a - p.nearness.a,
                            qi.nearness.b - p.nearness.b,
                            qi.nearness.c - p.nearness.c,
                        );
                        let h = Region::half_plane(a, b, cc, blo, bhi);
                        let mut v = Vec::new();
                        if let Ok((front, back)) = qi.region.split_by(&h) {
                            for (r, is_front) in [(front, true), (back, false)] {
                                if let Some(part) = Piece::new(r, qi.nearness, qi.face, qi.rank) {
                                    v.push((part, is_front));
                                }
                            }
                        }
                        v
                    }
                };
                for (part, front) in parts {
                    if front {
                        c.in_front += 1;
                        if let Ok(rest) = visible.difference(&part.region) {
                            visible = rest;
                        }
                        add(part, &mut pieces, &mut grid, &mut heap);
                    } else {
                        c.hidden += 1;
                    }
                }
            }
            if visible.area2() > 0 {
                c.fragments += 1;
                out.push(Fragment {
                    face: p.face,
                    region: visible,
                    nearness: p.nearness,
                });
            }
        }
        (out, c)
    }
}

impl HiddenSurface for WeilerAtherton {
    fn name(&self) -> &'static str {
        "weiler-atherton"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (frags, c) = Self::fragments(view);
        let (w, h) = (view.width(), view.height());
        let fills: Vec<(RasterPolygon, u32)> = frags
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                RasterPolygon::new(
                    f.region.contours.iter().map(|c| &c[..]),
                    FillRule::EvenOdd,
                    f.face,
                    f.nearness,
                    w,
                    h,
                )
                .map(|r| (r, i as u32))
            })
            .collect();
        let bins = Bins::from_rows(fills.iter().map(|(r, _)| (r.bbox[1], r.bbox[3])), h);
        let (kmin, kmax) = view.nearness_range();
        let (visible, _px) = render_face_bands(view, |b, out| {
            let mut n = 0u64;
            let y_lo = out.y0;
            let y_hi = (y_lo + BAND).min(h);
            let mut best = vec![f64::NEG_INFINITY; out.triangle.len()];
            for &i in bins.band(b) {
                let (r, _) = &fills[i as usize];
                r.for_each_pixel(y_lo, y_hi, |x, y| {
                    let k = r.nearness.at_centre(x, y);
                    let p = ((y - y_lo) * out.width + x) as usize;
                    // Fragments are disjoint but for the rounding of crossing points: where
                    // two meet, the nearer.
                    if k >= kmin && k <= kmax && k > best[p] {
                        best[p] = k;
                        out.put(x, y, r.face, k);
                        n += 1;
                    }
                });
            }
            n
        });
        let mut report = Report::default();
        report.add("polygons", c.polygons);
        report.add("backfaces_culled", c.backfaces_culled);
        report.add("clip_polygons", c.clip_polygons);
        report.add("clips", c.clips);
        report.add("hidden_parts", c.hidden);
        report.add("in_front_parts", c.in_front);
        report.add("plane_splits", c.plane_splits);
        report.add("fragments", c.fragments);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    #[test]
    fn agrees_with_the_zbuffer_outside_ties() {
        for case in testkit::scenes::suite(80, 64) {
            let view = case.shot.view().unwrap();
            let z = ZBuffer::default().render(&view).visible;
            let r = WeilerAtherton.render(&view);
            let cmp = r.visible.compare(&z, &view);
            assert_eq!(
                cmp.mismatches,
                0,
                "{}: {:?} ({})",
                case.name,
                &cmp.mismatch_positions[..cmp.mismatch_positions.len().min(8)],
                r.report
            );
        }
    }

    /// Regression: back faces of a closed mesh of non-planar quads are culled per triangle
    /// (the quads are split into their triangles), never by the face's own plane.
    #[test]
    fn non_planar_quads_of_a_closed_mesh_are_culled_per_triangle() {
        let shot = testkit::scenes::embedded("spot", 256, 256).unwrap();
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let r = WeilerAtherton.render(&view);
        assert!(r.report.get("backfaces_culled").unwrap() > 0);
        assert_eq!(r.visible.compare(&z, &view).mismatches, 0);
    }

    #[test]
    fn fragments_are_disjoint_and_cover_what_is_visible() {
        let shot = testkit::scenes::interpenetrating_boxes(2, 96, 96);
        let view = shot.view().unwrap();
        let (frags, c) = WeilerAtherton::fragments(&view);
        assert!(c.plane_splits > 0, "{c:?}");
        // The visible area: the sum of fragment areas is the area of their union.
        let union = frags
            .iter()
            .fold(Region::default(), |u, f| u.union(&f.region).unwrap());
        let sum: i128 = frags.iter().map(|f| f.region.area2()).sum();
        let rel = (sum - union.area2()) as f64 / union.area2() as f64;
        assert!(rel.abs() < 1e-6, "overlap {rel}");
    }
}
