//! Weiler–Atherton hidden-surface removal (Weiler and Atherton 1977, "Hidden surface
//! removal using polygon area sorting"): object precision, by polygon clipping.
//!
//! The polygons are the view's clipped screen polygons ([`View::screen_polygon`]: planar
//! convex faces whole, other faces as their triangles), each with its nearness plane and face
//! id, on the rasterizer's fixed-point grid and then on a grid [`FINE_BITS`] bits finer, where
//! every clip runs ([`raster_core::Region`]'s `wide_` operations: iOverlay's exact integer
//! overlay on 64-bit coordinates). They are sorted by nearest depth; the front one is the clip
//! polygon. What of it lies under the fragments already found is hidden (the mask, kept per
//! tile of an 8 x 8 grid over the image: every polygon there was compared with their clip
//! polygons when they were taken, and what of it was in front was cut from those fragments),
//! and a clip polygon hidden whole costs that one difference, or none where its tiles are
//! covered whole. Against what is left, every polygon still in the list whose box reaches it
//! is compared: one behind its plane over the whole overlap (decided at the vertices of its
//! own outline or of the boxes' overlap, nearness being affine over the image, with the
//! rounding of the two evaluations to spare) is left alone, to be hidden by the mask when its
//! turn comes; one whose convex outline an edge of either separates from it (exact integer
//! test) is apart; one in front over its whole outline, or the part of it beyond the line
//! where the two planes cross, is cut from the clip polygon (closer than rounding is
//! coplanar, and the smaller source triangle wins, as in the z-buffer), the exact outline of
//! the polygon itself, one cut at a time, never a clipped copy whose rounded crossings would
//! run along the clip polygon's edges. What is left is a visible fragment; the mask grows by
//! the clip polygon less those fronts. The polygons in front stay in the list, each compared
//! again when it is taken (cyclic overlap and interpenetration need no other case). So the
//! cost follows the output: a polygon hidden by what is visible costs one difference, a
//! visible one a cheap test per polygon its box reaches and a clip per polygon in front of it.
//!
//! Cost: O(n log n) for the sort, a difference against the mask's tiles per polygon
//! (O((m + k) log m) for m edges of mask and polygon and k crossings; the mask's edges are the
//! visible region's outline), O(1) tests per pair of boxes that overlap around a visible
//! polygon (a uniform grid finds them) and a clip per polygon in front. On the dense stacks of
//! `testkit::scenes::dense` (200 big overlapping triangles, 150 parallel quads) it runs within
//! about 10x of the z-buffer; the full bunny (69k triangles) takes 0.8 s at 512 x 512.
//!
//! Results: [`WeilerAtherton::fragments`] gives the fragments ([`Fragment::fine`] on the
//! fine grid; [`Fragment::region`] rounded to the raster grid) and [`check_fragments`] checks
//! them at object precision: pairwise disjoint and their union the covered region, to
//! [`FRAGMENT_TOLERANCE`] of the image area. The pixel stage paints each fragment's pixel
//! centres with its face id ([`raster_core::RasterPolygon`], top-left rule) and compares no
//! depth; `cargo xtask render --svg` writes the fragments.
//!
//! Ties and degenerate input: polygons of zero area are dropped. Crossing points are rounded
//! to the fine grid (2^-36 pixel; a few steps more where nearly parallel edges meet, as the
//! engine widens its snapping radius round by round) and fragments to the raster grid (2^-15
//! pixel) for painting,
//! so a centre that lies that close to an edge between two fragments is a tie (the edge is one
//! of theirs, or the line where their planes cross): a centre two rounded fragments reach goes
//! to the first in fragment order (report counter `shared_centres`), a covered centre none
//! reaches to the fragment nearest it (`gap_centres`). A region operation that fails (a
//! coordinate beyond the clipper's range, [`raster_core::raster::WIDE_LIMIT`]) is counted in
//! the report's [`Report::CLIP_FAILURES`], and verify and stress fail such a row; it is never
//! skipped silently.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::I64Vec2;
use raster_core::{
    FillRule, HiddenSurface, RasterPolygon, Region, Rendered, Report, ScreenPlane, View,
};

use raster_core::bands::{BAND, Bins, render_face_bands};

/// Weiler–Atherton hidden-surface removal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WeilerAtherton;

/// Bits the clipping grid is finer than the rasterizer's ([`raster_core::SUBPIXEL_BITS`]):
/// fragments are clipped on a grid of `2^(SUBPIXEL_BITS + FINE_BITS)` steps per pixel, so the
/// rounding of crossing points leaves slivers far below 1e-9 of any image's area.
pub const FINE_BITS: u32 = 22;

/// The largest overlap of fragments, and the largest difference between their union and the
/// covered region, that [`check_fragments`] allows: this fraction of the image area.
pub const FRAGMENT_TOLERANCE: f64 = 1e-9;

/// A visible fragment: a region of the image (fixed point), the face seen there and its
/// nearness plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragment {
    /// Face id.
    pub face: u32,
    /// The region, on the grid of [`raster_core::raster::snap`] ([`Fragment::fine`] rounded
    /// to it: what is rasterized).
    pub region: Region,
    /// The region as clipped, on the grid [`FINE_BITS`] finer: fragments are pairwise
    /// disjoint here, to the rounding of crossing points on this grid.
    pub fine: Region,
    /// Nearness over the image (larger is nearer).
    pub nearness: ScreenPlane,
}

impl Fragment {
    /// The contours in pixel coordinates.
    #[must_use]
    pub fn contours_px(&self) -> Vec<Vec<glam::DVec2>> {
        self.fine
            .contours
            .iter()
            .map(|c| c.iter().map(|&p| unfine(p)).collect())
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
    /// Clip polygons hidden whole by the fragments already found.
    pub hidden_whole: u64,
    /// Polygons clipped against a clip polygon's visible part.
    pub clips: u64,
    /// Pairs found behind the clip polygon without clipping (its plane nearer at every
    /// vertex of a box or polygon holding their overlap).
    pub behind_unclipped: u64,
    /// Pairs whose boxes overlap but whose convex outlines do not (a separating edge, exact).
    pub apart: u64,
    /// Inside parts behind their clip polygon (hidden).
    pub hidden: u64,
    /// Inside parts in front of their clip polygon (cyclic overlap, interpenetration).
    pub in_front: u64,
    /// Parts split where two planes cross.
    pub plane_splits: u64,
    /// Visible fragments.
    pub fragments: u64,
    /// Back faces left out.
    pub backfaces_culled: u64,
    /// Region operations that failed (a coordinate beyond the clipper's range): each one is
    /// an error of the result (the piece concerned is missing or not clipped), never
    /// skipped silently: [`Report::CLIP_FAILURES`].
    pub clip_failures: u64,
}

/// A polygon in the list: its region on the fine grid (normalised), box, plane and ids.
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
    // One convex contour (exactly: no turn of the other sense), for the separating-edge test.
    convex: bool,
}

/// True when `r` is one contour that turns one way only (collinear vertices allowed), by
/// exact integer cross products.
fn is_convex(r: &Region) -> bool {
    let [c] = &r.contours[..] else {
        return false;
    };
    let n = c.len();
    let (mut pos, mut neg) = (false, false);
    for i in 0..n {
        let (a, b, d) = (c[i], c[(i + 1) % n], c[(i + 2) % n]);
        let cross = i128::from(b.x - a.x) * i128::from(d.y - b.y)
            - i128::from(b.y - a.y) * i128::from(d.x - b.x);
        pos |= cross > 0;
        neg |= cross < 0;
    }
    n >= 3 && !(pos && neg)
}

/// True when an edge of convex contour `a` has every vertex of `b` on or beyond its line
/// (outside `a`): the two regions share no area (exact; touching counts as apart).
fn separated_by_an_edge_of(a: &[I64Vec2], b: &[I64Vec2]) -> bool {
    let n = a.len();
    // The sense `a` turns: its interior is on this side of each edge.
    let area: i128 = (0..n)
        .map(|i| {
            let (p, q) = (a[i], a[(i + 1) % n]);
            i128::from(p.x) * i128::from(q.y) - i128::from(q.x) * i128::from(p.y)
        })
        .sum();
    let sense = area.signum();
    (0..n).any(|i| {
        let (p, q) = (a[i], a[(i + 1) % n]);
        b.iter().all(|v| {
            let cross = i128::from(q.x - p.x) * i128::from(v.y - p.y)
                - i128::from(q.y - p.y) * i128::from(v.x - p.x);
            cross * sense <= 0
        })
    })
}

/// True when convex pieces `p` and `q` share no area (the separating axis theorem: for two
/// convex polygons some edge of one separates them when they do not overlap).
fn apart(p: &Piece, q: &Piece) -> bool {
    if !(p.convex && q.convex) {
        return false;
    }
    let (a, b) = (&p.region.contours[0], &q.region.contours[0]);
    separated_by_an_edge_of(a, b) || separated_by_an_edge_of(b, a)
}

/// Steps of the fine grid per pixel.
const FINE_ONE: i64 = 1 << (raster_core::SUBPIXEL_BITS + FINE_BITS);

/// A fine-grid point in pixels.
#[inline]
fn unfine(p: I64Vec2) -> glam::DVec2 {
    glam::DVec2::new(p.x as f64, p.y as f64) / FINE_ONE as f64
}

/// Nearness at a fine-grid point.
#[inline]
fn at(n: &ScreenPlane, p: I64Vec2) -> f64 {
    let q = unfine(p);
    n.a * q.x + n.b * q.y + n.c
}

/// The view's polygons as pieces on the fine grid, in scene order (back faces left out where
/// that is exact), and the counters of that stage.
fn input_pieces(view: &View<'_>, c: &mut Counts) -> Vec<Piece> {
    let cull = view.backface_cullable();
    let scene = view.scene();
    let mut pieces = Vec::new();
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
        let region = match Region::from_contour(contour)
            .scaled_up(FINE_BITS)
            .wide_normalized()
        {
            Ok(r) => r,
            Err(_) => {
                c.clip_failures += 1;
                continue;
            }
        };
        if region.area2() == 0 {
            continue; // zero area: nothing to see
        }
        let Some((lo, hi)) = region.bounds() else {
            continue;
        };
        let nearest = region
            .contours
            .iter()
            .flatten()
            .map(|&p| at(&sp.nearness, p))
            .fold(f64::NEG_INFINITY, f64::max);
        pieces.push(Piece {
            convex: is_convex(&region),
            region,
            lo,
            hi,
            nearness: sp.nearness,
            face: sp.face,
            rank: rank as u32,
            nearest,
        });
    }
    c.polygons = pieces.len() as u64;
    pieces
}

/// Where region `r` of piece `q` stands against the plane of `p`.
enum Standing {
    Behind,
    InFront,
    Crossing,
}

/// The slack of comparing two nearness values `kq`, `kp` computed in f64.
#[inline]
fn slack(kq: f64, kp: f64) -> f64 {
    raster_core::polygon::gamma(16) * (kq.abs() + kp.abs())
}

/// Where region `r` of `q` (its vertices) stands against `p`'s plane.
fn standing(r: &Region, q: &Piece, p: &Piece) -> Standing {
    let (mut plus, mut minus) = (false, false);
    for &v in r.contours.iter().flatten() {
        let (kq, kp) = (at(&q.nearness, v), at(&p.nearness, v));
        let d = kq - kp;
        let eps = slack(kq, kp);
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

/// True when `q` is behind `p` wherever they can overlap inside the box `lo..hi`: nearness is
/// affine, so it is enough that `p` is nearer, beyond rounding, at every vertex of a convex
/// shape holding the overlap (`q`'s own convex hull: its vertices; or the box where `q`'s
/// and the box meet). [`standing`] would find the same at the overlap's vertices.
fn behind_everywhere(q: &Piece, p: &Piece, lo: I64Vec2, hi: I64Vec2) -> bool {
    let behind_at = |pts: &mut dyn Iterator<Item = I64Vec2>| {
        let mut d_max = f64::NEG_INFINITY;
        let mut eps = 0.0f64;
        for v in pts {
            let (kq, kp) = (at(&q.nearness, v), at(&p.nearness, v));
            d_max = d_max.max(kq - kp);
            eps = eps.max(slack(kq, kp));
        }
        d_max < -eps
    };
    let (blo, bhi) = (lo.max(q.lo), hi.min(q.hi));
    let corners = [
        blo,
        I64Vec2::new(bhi.x, blo.y),
        bhi,
        I64Vec2::new(blo.x, bhi.y),
    ];
    behind_at(&mut corners.into_iter())
        || behind_at(&mut q.region.contours.iter().flatten().copied())
}

/// The part of the box `lo..hi` (fine grid) where `a x + b y + c >= 0`, `(x, y)` in pixels:
/// the box cut by the line in f64, its crossings rounded to the fine grid.
fn half_plane(a: f64, b: f64, c: f64, lo: I64Vec2, hi: I64Vec2) -> Region {
    Region::half_plane_on(a, b, c, lo, hi, FINE_BITS)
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

/// A uniform grid over the image of piece boxes (fine grid), for finding the pieces a box
/// reaches.
struct Grid {
    cell: i64,
    nx: i64,
    ny: i64,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(width: u32, height: u32, cell_px: u32) -> Self {
        let cell = i64::from(cell_px) * FINE_ONE;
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

/// Counters of the pixel stage: centres two fragments reach, centres none reaches.
#[derive(Debug, Default)]
struct PixelCounts {
    shared: u64,
    gaps: u64,
}

impl std::ops::AddAssign for PixelCounts {
    fn add_assign(&mut self, o: Self) {
        self.shared += o.shared;
        self.gaps += o.gaps;
    }
}

/// The distance in pixels from `p` (pixels) to region `r` (fine grid): 0 inside.
fn distance(r: &Region, p: glam::DVec2) -> f64 {
    let mut inside = false;
    let mut d2 = f64::INFINITY;
    for c in &r.contours {
        for i in 0..c.len() {
            let (a, b) = (unfine(c[i]), unfine(c[(i + 1) % c.len()]));
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            d2 = d2.min((a + ab * t - p).length_squared());
        }
    }
    if inside { 0.0 } else { d2.sqrt() }
}

/// `r` less every region of `cuts`, one at a time, largest first, until nothing is left: the
/// cuts overlap one another (they are whole polygons in front), and one overlay of them all
/// would pay for every crossing among them, most of them outside `r`.
fn subtract_each(
    mut r: Region,
    cuts: &[Region],
) -> Result<Region, raster_core::raster::RangeError> {
    let mut order: Vec<(i128, usize)> = cuts.iter().map(Region::area2).zip(0..).collect();
    order.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    for (_, i) in order {
        let Some((lo, hi)) = r.bounds() else {
            break;
        };
        let Some((clo, chi)) = cuts[i].bounds() else {
            continue;
        };
        if chi.x < lo.x || clo.x > hi.x || chi.y < lo.y || clo.y > hi.y {
            continue;
        }
        r = r.wide_difference(std::slice::from_ref(&cuts[i]))?;
        if r.area2() == 0 {
            return Ok(Region::default());
        }
    }
    Ok(r)
}

/// Counts a failed region operation and gives its value, if any.
fn ok<T>(r: Result<T, raster_core::raster::RangeError>, c: &mut Counts) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(_) => {
            c.clip_failures += 1;
            None
        }
    }
}

impl WeilerAtherton {
    /// The visible fragments of `view`, nearest clip polygon first, and the counters.
    /// Every failed region operation is counted in [`Counts::clip_failures`] (the result is
    /// then wrong where that piece lies, and verify fails it).
    #[must_use]
    pub fn fragments(view: &View<'_>) -> (Vec<Fragment>, Counts) {
        let (out, _, c) = Self::fragments_and_cover(view);
        (out, c)
    }

    /// [`WeilerAtherton::fragments`] and the region they cover (the union of every clip
    /// polygon less its fronts: the covered region, on the fine grid, in the tiles of
    /// [`Mask`]).
    fn fragments_and_cover(view: &View<'_>) -> (Vec<Fragment>, Vec<Region>, Counts) {
        let mut c = Counts::default();
        let pieces = input_pieces(view, &mut c);
        let mut grid = Grid::new(view.width(), view.height(), 16);
        let mut heap = BinaryHeap::with_capacity(pieces.len());
        for (i, p) in pieces.iter().enumerate() {
            grid.insert(i as u32, p.lo, p.hi);
            heap.push(Key(p.nearest, p.rank, i as u32));
        }
        // The union of the fragments found so far: whatever of a later clip polygon lies
        // under it is hidden (every piece under a fragment was clipped against its clip
        // polygon when that was taken, and what of it was in front was cut from the fragment).
        let mut mask = Mask::new(view.width(), view.height());
        let mut taken = vec![false; pieces.len()];
        let mut out = Vec::new();
        let mut near = Vec::new();
        while let Some(Key(_, _, id)) = heap.pop() {
            taken[id as usize] = true;
            let p = &pieces[id as usize];
            c.clip_polygons += 1;
            // Hidden by what is already visible.
            let Some(rest) = ok(mask.hide(&p.region, p.lo, p.hi), &mut c) else {
                continue;
            };
            let Some((lo, hi)) = rest.bounds().filter(|_| rest.area2() > 0) else {
                c.hidden_whole += 1;
                continue;
            };
            // Every piece still in the list that reaches it: its part inside, in front of
            // the clip polygon's plane, is not the clip polygon's to show.
            let mut fronts: Vec<Region> = Vec::new();
            grid.query(lo, hi, &mut near);
            for &j in &near {
                if taken[j as usize] {
                    continue;
                }
                let q = &pieces[j as usize];
                if q.hi.x < lo.x || q.lo.x > hi.x || q.hi.y < lo.y || q.lo.y > hi.y {
                    continue;
                }
                if behind_everywhere(q, p, lo, hi) {
                    c.behind_unclipped += 1;
                    continue;
                }
                if apart(p, q) {
                    c.apart += 1;
                    continue;
                }
                // Where q is nearer than p: all of q, none of it, or the part beyond the
                // line where their planes meet. Only its part over `rest` matters, and the
                // one difference below takes that: q's own exact outline is cut from
                // `rest`, never a clipped copy of it (whose rounded crossings would run
                // along `rest`'s edges).
                c.clips += 1;
                match standing(&q.region, q, p) {
                    Standing::Behind => c.hidden += 1,
                    Standing::InFront => {
                        c.in_front += 1;
                        fronts.push(q.region.clone());
                    }
                    Standing::Crossing => {
                        // q nearer where (q - p) . (x, y, 1) > 0.
                        c.plane_splits += 1;
                        let (a, b, cc) = (
                            q.nearness.a - p.nearness.a,
                            q.nearness.b - p.nearness.b,
                            q.nearness.c - p.nearness.c,
                        );
                        let h = half_plane(a, b, cc, q.lo, q.hi);
                        if let Some(front) = ok(q.region.wide_intersection(&h), &mut c)
                            && front.area2() > 0
                        {
                            c.in_front += 1;
                            fronts.push(front);
                        }
                    }
                }
            }
            // What the clip polygon shows: `rest` less the fronts. The mask grows by the
            // polygon less the fronts (the same union, as sets, since `rest` is the polygon
            // less the mask), so that the mask is built from the polygons' own edges only,
            // never from a difference's crossings rounded along its own edges.
            let (fine, shown) = if fronts.is_empty() {
                (rest, p.region.clone())
            } else {
                let Some(f) = ok(subtract_each(rest, &fronts), &mut c) else {
                    continue;
                };
                let Some(g) = ok(subtract_each(p.region.clone(), &fronts), &mut c) else {
                    continue;
                };
                (f, g)
            };
            if let Some((slo, shi)) = shown.bounds() {
                c.clip_failures += mask.add(&shown, slo, shi);
            }
            if fine.area2() == 0 {
                continue;
            }
            c.fragments += 1;
            out.push(Fragment {
                face: p.face,
                region: fine.rounded_down(FINE_BITS),
                fine,
                nearness: p.nearness,
            });
        }
        (out, mask.tiles, c)
    }
}

/// The union of the fragments found so far, kept per tile of an 8 x 8 grid over the image
/// (each tile's part clipped to it), so that a polygon is compared with the mask near it
/// only, and a tile covered whole hides what falls in it without any clip.
struct Mask {
    // Tile size in fine-grid steps.
    tw: i64,
    th: i64,
    tiles: Vec<Region>,
    full: Vec<bool>,
}

/// Tiles of the mask per side.
const MASK_TILES: i64 = 8;

impl Mask {
    fn new(width: u32, height: u32) -> Self {
        let side = |n: u32| ((i64::from(n) * FINE_ONE + MASK_TILES - 1) / MASK_TILES).max(1);
        let n = (MASK_TILES * MASK_TILES) as usize;
        Self {
            tw: side(width),
            th: side(height),
            tiles: vec![Region::default(); n],
            full: vec![false; n],
        }
    }

    /// The tiles the box `lo..hi` reaches.
    fn range(&self, lo: I64Vec2, hi: I64Vec2) -> impl Iterator<Item = usize> {
        let t = |v: i64, s: i64| v.div_euclid(s).clamp(0, MASK_TILES - 1);
        let (x0, x1, y0, y1) = (
            t(lo.x, self.tw),
            t(hi.x, self.tw),
            t(lo.y, self.th),
            t(hi.y, self.th),
        );
        (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (y * MASK_TILES + x) as usize))
    }

    fn rect(&self, i: usize) -> Region {
        let (x, y) = (i as i64 % MASK_TILES, i as i64 / MASK_TILES);
        let (x0, y0) = (x * self.tw, y * self.th);
        Region::from_contour(vec![
            I64Vec2::new(x0, y0),
            I64Vec2::new(x0 + self.tw, y0),
            I64Vec2::new(x0 + self.tw, y0 + self.th),
            I64Vec2::new(x0, y0 + self.th),
        ])
    }

    /// `r` (box `lo..hi`) less the mask.
    fn hide(
        &self,
        r: &Region,
        lo: I64Vec2,
        hi: I64Vec2,
    ) -> Result<Region, raster_core::raster::RangeError> {
        let mut parts = Vec::new();
        let mut all_full = true;
        for i in self.range(lo, hi) {
            all_full &= self.full[i];
            if !self.tiles[i].is_empty() {
                parts.push(self.tiles[i].clone());
            }
        }
        if all_full {
            return Ok(Region::default());
        }
        if parts.is_empty() {
            return Ok(r.clone());
        }
        r.wide_difference(&parts)
    }

    /// Adds `r` (box `lo..hi`) to the mask; the number of region operations that failed.
    fn add(&mut self, r: &Region, lo: I64Vec2, hi: I64Vec2) -> u64 {
        let mut failed = 0;
        for i in self.range(lo, hi).collect::<Vec<_>>() {
            if self.full[i] {
                continue;
            }
            let rect = self.rect(i);
            let Ok(part) = r.wide_intersection(&rect) else {
                failed += 1;
                continue;
            };
            if part.area2() == 0 {
                continue;
            }
            match Region::wide_union_all(&[std::mem::take(&mut self.tiles[i]), part]) {
                Ok(m) => {
                    self.full[i] = m.area2() == rect.area2();
                    self.tiles[i] = m;
                }
                Err(_) => failed += 1,
            }
        }
        failed
    }
}

/// What [`check_fragments`] measured, in square pixels: the fragments of a view against the
/// region the view's polygons cover, in exact region arithmetic on the fine grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragmentCheck {
    /// The image's area.
    pub image_area: f64,
    /// The sum of the fragments' areas.
    pub fragments_area: f64,
    /// The area of their union.
    pub union_area: f64,
    /// The area the view's polygons cover (their union, clipped to the image).
    pub covered_area: f64,
    /// The sum of the areas less the area of the union: where fragments overlap.
    pub overlap: f64,
    /// The area of the points in exactly one of the union and the covered region.
    pub coverage_error: f64,
    /// Region operations of the check that failed (a coordinate beyond the clipper's range).
    pub failures: u64,
}

impl FragmentCheck {
    /// True when no operation failed and both the overlap and the coverage error are at most
    /// [`FRAGMENT_TOLERANCE`] of the image area.
    #[must_use]
    pub fn passes(&self) -> bool {
        self.why().is_none()
    }

    /// Why the check fails, if it does.
    #[must_use]
    pub fn why(&self) -> Option<String> {
        let tol = FRAGMENT_TOLERANCE * self.image_area;
        if self.failures > 0 {
            Some(format!("{} region operations failed", self.failures))
        } else if self.overlap.abs() > tol {
            Some(format!(
                "fragments overlap by {:.3e} px^2 ({:.1e} of the image, at most {FRAGMENT_TOLERANCE:e})",
                self.overlap,
                self.overlap / self.image_area
            ))
        } else if self.coverage_error > tol {
            Some(format!(
                "the fragments' union differs from the covered region by {:.3e} px^2 ({:.1e} of the image, at most {FRAGMENT_TOLERANCE:e})",
                self.coverage_error,
                self.coverage_error / self.image_area
            ))
        } else {
            None
        }
    }
}

/// Checks Weiler–Atherton's fragments of `view` at object precision: they must be pairwise
/// disjoint (the sum of their areas is the area of their union) and their union must be the
/// region the view's polygons cover (the union of every polygon the method takes, back faces
/// left out where that is exact, clipped to the image), both to [`FRAGMENT_TOLERANCE`] of the
/// image area, in exact region arithmetic on the fine grid ([`Fragment::fine`]).
#[must_use]
pub fn check_fragments(view: &View<'_>, frags: &[Fragment]) -> FragmentCheck {
    let mut c = Counts::default();
    let pieces: Vec<Region> = input_pieces(view, &mut c)
        .into_iter()
        .map(|p| p.region)
        .collect();
    let mut failures = c.clip_failures;
    let px2 = |a2: i128| a2 as f64 / 2.0 / (FINE_ONE as f64 * FINE_ONE as f64);
    let (w, h) = (i64::from(view.width()), i64::from(view.height()));
    let image = Region::from_contour(vec![
        I64Vec2::ZERO,
        I64Vec2::new(w * FINE_ONE, 0),
        I64Vec2::new(w * FINE_ONE, h * FINE_ONE),
        I64Vec2::new(0, h * FINE_ONE),
    ]);
    let mut op = |r: Result<Region, raster_core::raster::RangeError>| {
        r.unwrap_or_else(|_| {
            failures += 1;
            Region::default()
        })
    };
    let covered = op(Region::wide_union_all(&pieces));
    let covered = op(covered.wide_intersection(&image));
    let fine: Vec<Region> = frags.iter().map(|f| f.fine.clone()).collect();
    let union = op(Region::wide_union_all(&fine));
    let xor = op(union.wide_xor(&covered));
    let sum: i128 = fine.iter().map(Region::area2).sum();
    FragmentCheck {
        image_area: (w * h) as f64,
        fragments_area: px2(sum),
        union_area: px2(union.area2()),
        covered_area: px2(covered.area2()),
        overlap: px2(sum - union.area2()),
        coverage_error: px2(xor.area2()),
        failures,
    }
}

impl HiddenSurface for WeilerAtherton {
    fn name(&self) -> &'static str {
        "weiler-atherton"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (frags, cover, c) = Self::fragments_and_cover(view);
        let (w, h) = (view.width(), view.height());
        let raster = |r: &Region, face: u32, n: ScreenPlane| {
            RasterPolygon::new(
                r.contours.iter().map(|c| &c[..]),
                FillRule::EvenOdd,
                face,
                n,
                w,
                h,
            )
        };
        let fills: Vec<(RasterPolygon, u32)> = frags
            .iter()
            .enumerate()
            .filter_map(|(i, f)| raster(&f.region, f.face, f.nearness).map(|r| (r, i as u32)))
            .collect();
        let flat = ScreenPlane {
            a: 0.0,
            b: 0.0,
            c: 0.0,
        };
        let cover: Vec<RasterPolygon> = cover
            .iter()
            .filter(|t| !t.is_empty())
            .filter_map(|t| raster(&t.rounded_down(FINE_BITS), 0, flat))
            .collect();
        let bins = Bins::from_rows(fills.iter().map(|(r, _)| (r.bbox[1], r.bbox[3])), h);
        let (kmin, kmax) = view.nearness_range();
        let (visible, PixelCounts { shared, gaps }) = render_face_bands(view, |b, out| {
            let (mut shared, mut gaps) = (0u64, 0u64);
            let y_lo = out.y0;
            let y_hi = (y_lo + BAND).min(h);
            let mut painted = vec![false; out.triangle.len()];
            let put = |out: &mut raster_core::bands::BandOut<'_>, f: &Fragment, x, y| {
                let k = f.nearness.at_centre(x, y).clamp(kmin, kmax);
                out.put(x, y, f.face, k);
            };
            for &i in bins.band(b) {
                let (r, fi) = &fills[i as usize];
                r.for_each_pixel(y_lo, y_hi, |x, y| {
                    let p = ((y - y_lo) * out.width + x) as usize;
                    // Fragments are disjoint; a centre two of them reach (their edges
                    // rounded to the raster grid pass within a grid step of it: a tie) goes
                    // to the first in fragment order. No depth is compared.
                    if painted[p] {
                        shared += 1;
                        return;
                    }
                    painted[p] = true;
                    put(out, &frags[*fi as usize], x, y);
                });
            }
            // A covered centre no rounded fragment reaches lies within a grid step of the
            // edge between two fragments: it goes to the first fragment within `GAP` of
            // it (a tie, by the edge of one of the two or the line where their planes
            // cross).
            for cover in &cover {
                cover.for_each_pixel(y_lo, y_hi, |x, y| {
                    let p = ((y - y_lo) * out.width + x) as usize;
                    if painted[p] {
                        return;
                    }
                    gaps += 1;
                    let centre = glam::DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                    let best = bins
                        .band(b)
                        .iter()
                        .map(|&i| fills[i as usize].1 as usize)
                        .map(|fi| (distance(&frags[fi].fine, centre), fi))
                        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    if let Some((_, fi)) = best {
                        painted[p] = true;
                        put(out, &frags[fi], x, y);
                    }
                });
            }
            PixelCounts { shared, gaps }
        });
        let mut report = Report::default();
        report.add("polygons", c.polygons);
        report.add("backfaces_culled", c.backfaces_culled);
        report.add("clip_polygons", c.clip_polygons);
        report.add("hidden_whole", c.hidden_whole);
        report.add("clips", c.clips);
        report.add("behind_unclipped", c.behind_unclipped);
        report.add("apart", c.apart);
        report.add("hidden_parts", c.hidden);
        report.add("in_front_parts", c.in_front);
        report.add("plane_splits", c.plane_splits);
        report.add("fragments", c.fragments);
        report.add("shared_centres", shared);
        report.add("gap_centres", gaps);
        report.add(Report::CLIP_FAILURES, c.clip_failures);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;
    use raster_core::Framebuffer;

    /// Fragments, the fragment check and agreement with the z-buffer outside ties on `view`.
    fn check(name: &str, view: &View<'_>) -> Counts {
        let (frags, c) = WeilerAtherton::fragments(view);
        assert_eq!(c.clip_failures, 0, "{name}: {c:?}");
        let fc = check_fragments(view, &frags);
        assert!(fc.passes(), "{name}: {:?} {fc:?}", fc.why());
        let z = ZBuffer::default().render(view).visible;
        let r = WeilerAtherton.render(view);
        assert_eq!(r.report.get(Report::CLIP_FAILURES), Some(0));
        let cmp = r.visible.compare(&z, view);
        let at: Vec<_> = cmp
            .mismatch_positions
            .iter()
            .take(4)
            .map(|&(x, y)| (x, y, r.visible.ids().get(x, y), z.ids().get(x, y)))
            .collect();
        assert_eq!(cmp.mismatches, 0, "{name}: {at:?} ({})", r.report);
        c
    }

    #[test]
    fn every_suite_scene_passes_the_fragment_check_and_agrees_with_the_zbuffer() {
        for case in testkit::scenes::suite(80, 64) {
            check(&case.name, &case.shot.view().unwrap());
        }
    }

    /// The dense stacks: 200 big triangles (at the origin and at 1e6) and 150 parallel quads,
    /// at a cost that follows what is visible.
    #[test]
    fn dense_stacks_pass_the_fragment_check_and_agree_with_the_zbuffer() {
        for case in testkit::scenes::dense(96, 96) {
            let c = check(&case.name, &case.shot.view().unwrap());
            // The cost follows the output: most polygons are hidden whole by the mask, and
            // the pairs clipped stay a small multiple of the polygons (not of the pairs of
            // overlapping boxes: about 3000 here).
            assert!(2 * c.hidden_whole > c.polygons, "{}: {c:?}", case.name);
            assert!(c.clips <= 4 * c.polygons, "{}: {c:?}", case.name);
        }
    }

    /// A region operation that fails is counted, never skipped: the counter the report
    /// carries as `clip_failures`, which verify and stress fail.
    #[test]
    fn a_failed_region_operation_is_counted() {
        let mut c = Counts::default();
        let far = Region::from_contour(vec![
            I64Vec2::ZERO,
            I64Vec2::new(raster_core::raster::WIDE_LIMIT, 0),
            I64Vec2::new(0, 5),
        ]);
        assert!(ok(far.wide_intersection(&far), &mut c).is_none());
        assert!(ok(subtract_each(far.clone(), &[far]), &mut c).is_none());
        assert_eq!(c.clip_failures, 2);
        let shot = testkit::scenes::cyclic_overlap(32, 32);
        let r = WeilerAtherton.render(&shot.view().unwrap());
        assert_eq!(r.report.get(Report::CLIP_FAILURES), Some(0));
        assert!(!r.report.clip_failed());
    }

    /// Same fragments and visible set for any thread count.
    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let shot = testkit::scenes::dense_triangles(7, 200, 64, 64);
        let view = shot.view().unwrap();
        let run = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| {
                    (
                        WeilerAtherton::fragments(&view).0,
                        WeilerAtherton.render(&view),
                    )
                })
        };
        let (a, b) = (run(1), run(3));
        assert_eq!(a.0, b.0);
        assert_eq!(a.1, b.1);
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

    /// The check fails fragments that overlap (every polygon shown whole: a Weiler–Atherton
    /// that clips nothing) and fragments that miss part of the covered region.
    #[test]
    fn the_fragment_check_fails_overlaps_and_gaps() {
        let shot = testkit::scenes::interpenetrating_boxes(2, 96, 96);
        let view = shot.view().unwrap();
        let (frags, c) = WeilerAtherton::fragments(&view);
        assert!(c.plane_splits > 0, "{c:?}");
        assert!(check_fragments(&view, &frags).passes());
        let mut n = Counts::default();
        let whole: Vec<Fragment> = input_pieces(&view, &mut n)
            .into_iter()
            .map(|p| Fragment {
                face: p.face,
                region: p.region.rounded_down(FINE_BITS),
                fine: p.region,
                nearness: p.nearness,
            })
            .collect();
        let fc = check_fragments(&view, &whole);
        assert!(fc.overlap > 1.0 && !fc.passes(), "{fc:?}");
        let fewer = &frags[1..];
        let fc = check_fragments(&view, fewer);
        assert!(fc.coverage_error > 1.0 && !fc.passes(), "{fc:?}");
    }
}
