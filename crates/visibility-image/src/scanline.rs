//! The scanline algorithm (Wylie, Romney, Evans and Erdahl 1967; Bouknight 1970; Watkins
//! 1970): the seed's extension of the Y-X algorithm to hidden surfaces, one scanline at a
//! time, with its three tables ("llista de polígons, taula de costats, llista de costats
//! actius").
//!
//! - The polygon table: the view's screen polygons on the rasterizer's fixed-point grid
//!   (the z-buffer's snapped vertices), each with its nearness plane, face id, tie key and an
//!   in/out flag (its winding number on the current span, non-zero rule). A face is one
//!   polygon, scanned whole — concave or not, never triangulated — when the z-buffer would
//!   give all of it one plane: it is unclipped, every triangle of it with snapped area has the
//!   same nearness plane (equal as numbers) and the same orientation on screen, and its
//!   triangles' edges cancel to its outline. Its coverage is then exactly the union of its
//!   triangles' (the outline's winding number is the sum of theirs, and the top-left rule is
//!   the winding number at the centre moved by an infinitesimal `(e, e^2)`, see
//!   [`raster_core::RasterPolygon`]), and its depths are theirs. Any other face is entered as
//!   its triangles, a clipped triangle as its clipped polygon (the z-buffer's fan of it, when
//!   the fan's pieces are wound alike; else the pieces). The rounding of the view transform
//!   gives most faces of a general view slightly different planes per triangle, so on the
//!   suite the faces scanned whole are the flat ones seen square on (13 of the Cornell box's
//!   quads, a few generated faces, the concave comb of the tests); Spot's non-planar quads
//!   and the triangle meshes are their triangles. Back faces are left out of the table
//!   where that is exact (closed, outward objects beyond the near plane,
//!   [`View::backface_cullable`]), triangle by triangle by the z-buffer's own test, and
//!   counted (`backfaces_culled`).
//! - The edge table: every non-horizontal polygon edge with its rows (centres with `top.y <=
//!   Y < bottom.y`), its x at its first row as a fixed-point numerator over a denominator,
//!   the exact numerator step per row and its polygon, bucketed by first scanline (a counting
//!   sort, one table per chunk of faces, built in parallel); the first row of each band of
//!   32 rows (`BAND`) also carries the edges still active from above, so that bands are
//!   scanned independently, in parallel.
//! - The active edge list: the edges crossing the current scanline, each as the first pixel
//!   whose centre is on or right of its crossing, kept as an exact integer quotient and
//!   remainder and stepped from row to row by adding the step's quotient and remainder
//!   (edge coherence: no division after an edge's first row, no rounding ever). It is kept
//!   sorted by x: the pass that steps the edges and drops the finished ones re-sorts by
//!   insertion (the order mostly holds from row to row), then the row's entering edges,
//!   sorted, are merged in.
//!
//! Between consecutive crossings the span's polygon set (flags on) is constant. Depth is
//! compared only where that set changes, at a span's first pixel, and where two planes cross
//! inside a span: the nearest polygon at the span's first pixel is found by evaluating every
//! plane as the z-buffer does; the pixel where another plane may overtake it is estimated
//! from the two lines' crossing (nearness is affine along the scanline), and the nearest is
//! proved nearest up to the pixel before by comparing the planes at both ends of that run
//! with the rounding of the evaluations to spare (16 ulp of the terms' magnitudes; the
//! difference of two planes is affine, so that margin at both ends holds at every centre
//! between); where the proof fails, near a crossing or between planes within rounding of
//! each other, the run is halved, down to single pixels settled by evaluation (a
//! penetration split where the winner changes). Spans of fewer than `SHORT_SPAN` (3)
//! pixels, most spans of a dense mesh, skip the search: each centre is settled by
//! evaluation at once (the search's last step), so they leave no run for coherence. Scanline coherence: when the previous
//! scanline had a span with the same polygon set over an overlapping x range, its winner is
//! tried first and, when the proof holds over the whole span, reused without the search (a
//! coherent reuse). Ties: equal nearness keeps the polygon of the smaller scene triangle
//! index, as the z-buffer does (triangles are in face order, so across faces this is the
//! z-buffer's own winner), and a nearness outside `[near, far]` (a rounding at the clip
//! edges) is rejected per pixel, so the face ids and depths are the z-buffer's bit for bit
//! (tested on the suite; no triangle ids, as a polygon method). Degenerate input:
//! zero-area triangles and edge-on planes are left out as the z-buffer leaves them out,
//! horizontal edges cross no scanline, polygons with no centre inside never enter a span, and
//! coordinates beyond [`raster_core::raster::MAX_FIXED`] are refused. Counters: polygons,
//! whole faces, edges, active-edge updates, spans, depth comparisons, penetration splits,
//! coherent reuses, and rows on which a polygon had more than two active edges. Cost: O(n)
//! to build the tables for n edges; per scanline O(e) to step e active edges plus the
//! insertion sort (O(e) while the order holds, O(e^2) at worst) and the merge; per span
//! O(p) for p polygons in it, plus O(p log w) per crossing inside it; in parallel over bands
//! of scanlines, the same result for any thread count.

use glam::DVec3;
use raster_core::raster::snap;
use raster_core::{ClipScratch, HiddenSurface, Rendered, Report, ScreenPlane, View};
use rayon::prelude::*;

use raster_core::bands::{BandOut, render_face_bands_of};

/// Spans of fewer pixels than this are settled centre by centre (each pixel's nearest
/// polygon by evaluation), without the search for crossings and its proofs, which cost more
/// than they save over so few pixels (the spans of a dense mesh's small triangles).
const SHORT_SPAN: u32 = 3;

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
        updates: u64,
        reuses: u64,
        many_edge_rows: u64,
    }
}

/// One entry of the polygon table.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Poly {
    face: u32,
    /// The smallest scene triangle index of the polygon (the z-buffer's tie order).
    key: u32,
    plane: ScreenPlane,
}

/// One entry of the edge table: a non-horizontal edge for rows `y0..=y1`, whose crossing at
/// row `y` has the first pixel with its centre on or right of it at `ceil(m / den)`, `m = m0
/// + (y - y0) step`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Edge {
    y0: u32,
    y1: u32,
    m0: i64,
    step: i64,
    den: i64,
    wind: i32,
    /// Its polygon in the polygon table.
    poly: u32,
    /// Its polygon has more than three edges (may cross a scanline more than twice).
    multi: bool,
}

/// Largest fixed-point coordinate magnitude accepted (as [`raster_core::raster::MAX_FIXED`]),
/// so that the numerators stay inside i64.
const MAX_FIXED: i64 = raster_core::raster::MAX_FIXED;
const ONE: i64 = 1 << raster_core::SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;

impl Edge {
    /// The edge from `a` to `b` (snapped), for an image `height` rows high; None when
    /// horizontal or crossing no row centre of the image.
    fn new(a: [i64; 2], b: [i64; 2], height: u32) -> Option<Self> {
        if a[1] == b[1] {
            return None;
        }
        let (top, bot, wind) = if a[1] < b[1] { (a, b, 1) } else { (b, a, -1) };
        // Rows whose centre Y = y ONE + HALF has top.y <= Y < bot.y.
        let first = (top[1] - HALF + ONE - 1).div_euclid(ONE).max(0);
        let last = ((bot[1] - HALF + ONE - 1).div_euclid(ONE) - 1).min(i64::from(height) - 1);
        if first > last {
            return None;
        }
        let (dx, dy) = (bot[0] - top[0], bot[1] - top[1]);
        let y_centre = first * ONE + HALF;
        Some(Self {
            y0: first as u32,
            y1: last as u32,
            m0: top[0] * dy + (y_centre - top[1]) * dx - HALF * dy,
            step: ONE * dx,
            den: ONE * dy,
            wind,
            poly: 0,
            multi: false,
        })
    }
}

/// An entry of the active edge list: the edge's crossing pixel at the current row, as an
/// exact quotient and remainder of its numerator, and the step's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Active {
    /// First pixel whose centre is on or right of the crossing: `q + (r != 0)` for the
    /// quotient `q` and remainder `r` of the numerator by `den`.
    x: i64,
    r: i64,
    sq: i64,
    sr: i64,
    den: i64,
    y1: u32,
    /// Its polygon in the polygon table.
    poly: u32,
    wind: i8,
    multi: bool,
}

impl Active {
    /// Edge `e` entering the active list at row `y` (`e.y0 <= y <= e.y1`).
    #[inline]
    fn enter(e: &Edge, y: u32) -> Self {
        let m = e.m0 + i64::from(y - e.y0) * e.step;
        let (q, r) = (m.div_euclid(e.den), m.rem_euclid(e.den));
        let (sq, sr) = (e.step.div_euclid(e.den), e.step.rem_euclid(e.den));
        Self {
            x: q + i64::from(r != 0),
            r,
            sq,
            sr,
            den: e.den,
            y1: e.y1,
            wind: e.wind as i8,
            poly: e.poly,
            multi: e.multi,
        }
    }

    /// To the next row: exact integer stepping (no division).
    #[inline]
    fn step(&mut self) {
        let mut q = self.x - i64::from(self.r != 0) + self.sq;
        self.r += self.sr;
        if self.r >= self.den {
            self.r -= self.den;
            q += 1;
        }
        self.x = q + i64::from(self.r != 0);
    }
}

/// The polygon table and the edge table of a view, and what building them found.
#[derive(Debug, Default)]
struct Tables {
    polys: Vec<Poly>,
    edges: Vec<Edge>,
    /// Faces of more than one triangle scanned whole.
    whole_faces: u64,
    /// Back-facing triangles left out where that is exact.
    backfaces_culled: u64,
    /// Edges in the edge table (after the chunks are gathered).
    edge_count: u64,
}

impl Tables {
    /// Appends the polygon of snapped contour `pts` (any orientation).
    fn push(&mut self, pts: &[[i64; 2]], face: u32, key: u32, plane: ScreenPlane, height: u32) {
        let far = |p: &[i64; 2]| p[0].abs() > MAX_FIXED || p[1].abs() > MAX_FIXED;
        if pts.len() < 3 || pts.iter().any(far) {
            return;
        }
        let first = self.edges.len();
        for (i, &a) in pts.iter().enumerate() {
            let b = pts[(i + 1) % pts.len()];
            if let Some(e) = Edge::new(a, b, height) {
                self.edges.push(e);
            }
        }
        let poly = self.polys.len() as u32;
        let multi = self.edges.len() - first > 3;
        for e in &mut self.edges[first..] {
            e.poly = poly;
            e.multi = multi;
        }
        if self.edges.len() > first {
            self.polys.push(Poly { face, key, plane });
        }
    }
}

/// The edge table in scanline order: for each row `y`, `table[start[y]..start[y + 1]]` are
/// the edges whose first row is `y`, and, where `y` begins a band of [`BAND`] rows, the edges
/// that began above and are still active, so that each band starts on its own.
fn edge_table(edges: &[Edge], height: u32) -> (Vec<u32>, Vec<Edge>) {
    let rows = |e: &Edge| {
        let first_band_start = (e.y0 / BAND + 1) * BAND;
        std::iter::once(e.y0).chain((first_band_start..=e.y1).step_by(BAND as usize))
    };
    let mut start = vec![0u32; height as usize + 1];
    for e in edges {
        for y in rows(e) {
            start[y as usize + 1] += 1;
        }
    }
    for y in 0..height as usize {
        start[y + 1] += start[y];
    }
    let mut fill = start.clone();
    let mut table = vec![Edge::default(); start[height as usize] as usize];
    for e in edges {
        for y in rows(e) {
            table[fill[y as usize] as usize] = *e;
            fill[y as usize] += 1;
        }
    }
    (start, table)
}

/// Twice the signed area of snapped triangle `p`.
#[inline]
fn area2(p: [[i64; 2]; 3]) -> i64 {
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
}

/// Rows per band, the unit of parallel work: each band enters the edges still active from
/// above anew, so taller bands enter fewer edges twice and keep more rows of coherence.
const BAND: u32 = 32;

/// Faces per unit of parallel work when building the tables.
const FACE_CHUNK: usize = 4096;

/// Builds the polygon and edge tables of `view` (see the module doc), in face order: the
/// polygons, and the edges in lists of consecutive polygons.
fn build_tables(view: &View<'_>) -> (Tables, Vec<ChunkEdges>) {
    let scene = view.scene();
    let tf = scene.triangle_faces();
    let tris = scene.triangles();
    let n_faces = scene.face_count();
    // Each face's triangles, as a range (triangles are in face order).
    let mut start = vec![0u32; n_faces + 1];
    for &f in tf {
        if let Some(s) = start.get_mut(f as usize + 1) {
            *s += 1;
        }
    }
    for f in 0..n_faces {
        start[f + 1] += start[f];
    }
    let sv = view.screen_vertices();
    let h = view.height();
    // Back faces are left out where that is exact ([`View::backface_cullable`]), triangle by
    // triangle as the z-buffer decides it, so the polygon table holds what the z-buffer draws.
    let cull = view.backface_cullable();
    let faces = scene.faces();
    let chunks: Vec<(Tables, ChunkEdges)> = (0..n_faces.div_ceil(FACE_CHUNK))
        .into_par_iter()
        .map(|ci| {
            let mut out = Tables::default();
            let mut scratch = ClipScratch::default();
            let mut pts: Vec<[i64; 2]> = Vec::new();
            for f in ci * FACE_CHUNK..((ci + 1) * FACE_CHUNK).min(n_faces) {
                let range = start[f]..start[f + 1];
                if range.is_empty() {
                    continue;
                }
                let culls = cull.get(faces[f].object as usize).copied().unwrap_or(false);
                let back = |t: u32| culls && view.is_back_facing(&view.triangle(t));
                // A face whose triangles are all back faces is left out; one whose triangles
                // the test splits is entered triangle by triangle.
                let backs = range.clone().filter(|&t| back(t)).count();
                if backs == range.len() {
                    out.backfaces_culled += backs as u64;
                    continue;
                }
                if range.len() > 1
                    && backs == 0
                    && whole_face(view, f as u32, range.clone(), &sv, &mut pts)
                {
                    let t0 = range.start;
                    let plane = whole_plane(view, range.clone(), &sv);
                    if let Some(plane) = plane {
                        out.push(&pts, f as u32, t0, plane, h);
                        out.whole_faces += 1;
                        continue;
                    }
                }
                for t in range {
                    if backs > 0 && back(t) {
                        out.backfaces_culled += 1;
                        continue;
                    }
                    let idx = tris[t as usize];
                    triangle_polygons(view, t, idx, &sv, &mut scratch, &mut pts, &mut out);
                }
            }
            let (start, table) = edge_table(&out.edges, h);
            // Freed here, in parallel, once in the table.
            out.edge_count = out.edges.len() as u64;
            out.edges = Vec::new();
            (
                out,
                ChunkEdges {
                    offset: 0,
                    start,
                    table,
                },
            )
        })
        .collect();
    let mut all = Tables::default();
    let mut edges = Vec::with_capacity(chunks.len());
    for (t, mut e) in chunks {
        e.offset = all.polys.len() as u32;
        all.edge_count += t.edge_count;
        all.polys.extend_from_slice(&t.polys);
        all.whole_faces += t.whole_faces;
        all.backfaces_culled += t.backfaces_culled;
        edges.push(e);
    }
    (all, edges)
}

/// The edge table of the polygons of one chunk of faces (see [`edge_table`]), their
/// polygon indices counted from `offset` in the polygon table.
#[derive(Debug)]
struct ChunkEdges {
    offset: u32,
    start: Vec<u32>,
    table: Vec<Edge>,
}

impl ChunkEdges {
    /// The edges of row `y`.
    #[inline]
    fn row(&self, y: u32) -> &[Edge] {
        &self.table[self.start[y as usize] as usize..self.start[y as usize + 1] as usize]
    }
}

/// The common plane of the triangles in `range` with snapped area (None when none has one).
fn whole_plane(
    view: &View<'_>,
    range: std::ops::Range<u32>,
    sv: &[raster_core::ScreenVertex],
) -> Option<ScreenPlane> {
    let tris = view.scene().triangles();
    range
        .filter(|&t| area2(tris[t as usize].map(|i| sv[i as usize].fixed)) != 0)
        .find_map(|t| view.nearness_plane(view.triangle(t)))
}

/// Can face `f` (triangles `range`, at least two) be scanned whole with the z-buffer's
/// coverage and depths? Then `pts` is its snapped outline. See the module doc.
fn whole_face(
    view: &View<'_>,
    f: u32,
    range: std::ops::Range<u32>,
    sv: &[raster_core::ScreenVertex],
    pts: &mut Vec<[i64; 2]>,
) -> bool {
    let scene = view.scene();
    let verts = scene.face_vertices(f);
    if verts.iter().any(|&i| sv[i as usize].code != 0) {
        return false;
    }
    // Same orientation and the same plane, bit for bit, for every triangle with area.
    let tris = scene.triangles();
    let mut sign = 0i64;
    let mut plane: Option<ScreenPlane> = None;
    for t in range.clone() {
        let idx = tris[t as usize];
        let a = area2(idx.map(|i| sv[i as usize].fixed));
        if a == 0 {
            continue;
        }
        if sign != 0 && sign != a.signum() {
            return false;
        }
        sign = a.signum();
        let Some(p) = view.nearness_plane(view.triangle(t)) else {
            return false;
        };
        // Equal as numbers: a zero's sign (the plane of a face parallel to the image) changes
        // an evaluation only where it is zero, which no view volume's nearness is.
        if plane.is_some_and(|q: ScreenPlane| q.a != p.a || q.b != p.b || q.c != p.c) {
            return false;
        }
        plane = Some(p);
    }
    if plane.is_none() {
        return false;
    }
    // The triangles' edges, as chains, cancel to the outline: every undirected edge's signed
    // count (sorted, so O(k log k) for k edges) sums to zero.
    let mut count: Vec<(u32, u32, i32)> = Vec::with_capacity(3 * range.len() + verts.len());
    let mut add = |a: u32, b: u32, s: i32| {
        if a != b {
            count.push(if a < b { (a, b, s) } else { (b, a, -s) });
        }
    };
    for t in range {
        let idx = tris[t as usize];
        for k in 0..3 {
            add(idx[k], idx[(k + 1) % 3], 1);
        }
    }
    for k in 0..verts.len() {
        add(verts[k], verts[(k + 1) % verts.len()], -1);
    }
    count.sort_unstable();
    if count
        .chunk_by(|p, q| (p.0, p.1) == (q.0, q.1))
        .any(|run| run.iter().map(|c| c.2).sum::<i32>() != 0)
    {
        return false;
    }
    pts.clear();
    pts.extend(verts.iter().map(|&i| sv[i as usize].fixed));
    true
}

/// The polygon table entries of scene triangle `t` (vertices `idx`): itself when unclipped,
/// its clipped polygon (or the pieces of the z-buffer's fan of it) when clipped.
fn triangle_polygons(
    view: &View<'_>,
    t: u32,
    idx: [u32; 3],
    sv: &[raster_core::ScreenVertex],
    scratch: &mut ClipScratch,
    pts: &mut Vec<[i64; 2]>,
    out: &mut Tables,
) {
    let face = view.scene().triangle_faces()[t as usize];
    let h = view.height();
    let s = idx.map(|i| sv[i as usize]);
    if s[0].code & s[1].code & s[2].code != 0 {
        return;
    }
    let vv: [DVec3; 3] = view.triangle(t);
    if s[0].code | s[1].code | s[2].code == 0 {
        let p = s.map(|v| v.fixed);
        if area2(p) == 0 {
            return;
        }
        if let Some(plane) = view.nearness_plane(vv) {
            out.push(&p, face, t, plane, h);
        }
        return;
    }
    let Some(plane) = view.nearness_plane(vv) else {
        return;
    };
    let Some(poly) = view.clip_polygon(vv, true, scratch) else {
        return;
    };
    pts.clear();
    pts.extend(poly.iter().map(|&c| {
        let q = view.clip_to_screen(c);
        [snap(q.x), snap(q.y)]
    }));
    if pts.len() < 3 {
        return;
    }
    // The fan's pieces with area all wound alike: the polygon covers what they cover.
    let fan = |i: usize| [pts[0], pts[i], pts[i + 1]];
    let signs: Vec<i64> = (1..pts.len() - 1)
        .map(|i| area2(fan(i)).signum())
        .filter(|&s| s != 0)
        .collect();
    if signs.windows(2).all(|w| w[0] == w[1]) {
        let p = std::mem::take(pts);
        out.push(&p, face, t, plane, h);
        *pts = p;
    } else {
        for i in 1..pts.len() - 1 {
            let p = fan(i);
            if area2(p) != 0 {
                out.push(&p, face, t, plane, h);
            }
        }
    }
}

/// A resolved span of the previous scanline with a single winner.
#[derive(Debug, Clone, Copy)]
struct Done {
    x0: u32,
    x1: u32,
    set: (u32, u32),
    winner: u32,
}

impl HiddenSurface for Scanline {
    fn name(&self) -> &'static str {
        "scanline"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (w, h) = (view.width(), view.height());
        let (tables, edges) = build_tables(view);
        let polys = &tables.polys;
        let range = view.nearness_range();
        let (visible, c) = render_face_bands_of(view, BAND, |_, out| {
            let mut c = Counts::default();
            let y0 = out.y0;
            let y_hi = (y0 + BAND).min(h);
            let band = &polys[..];
            let mut active: Vec<Active> = Vec::new();
            let (mut entering, mut merged): (Vec<Active>, Vec<Active>) = (Vec::new(), Vec::new());
            let mut keys: Vec<u64> = Vec::new();
            // The polygons whose flag is on, with their winding numbers; crossings on this
            // row of polygons of more than three edges.
            let mut set: Vec<u32> = Vec::new();
            let mut wind: Vec<i32> = Vec::new();
            let mut many: Vec<(u32, u32)> = Vec::new();
            let (mut prev, mut cur): (Vec<Done>, Vec<Done>) = (Vec::new(), Vec::new());
            let (mut prev_sets, mut cur_sets): (Vec<u32>, Vec<u32>) = (Vec::new(), Vec::new());
            let mut sorted: Vec<u32> = Vec::new();
            for y in y0..y_hi {
                // The active edge list (sorted by x): this row's edges, sorted, are merged in.
                entering.clear();
                for ch in &edges {
                    entering.extend(ch.row(y).iter().map(|e| {
                        let mut a = Active::enter(e, y);
                        a.poly += ch.offset;
                        a
                    }));
                }
                if !entering.is_empty() {
                    // Sorted as keys (x, then position: |x| stays below 2^17 pixels for
                    // coordinates within MAX_FIXED), not as records.
                    keys.clear();
                    keys.extend(entering.iter().enumerate().map(|(j, a)| {
                        ((a.x.clamp(-(1 << 30), 1 << 30) + (1 << 30)) as u64) << 32 | j as u64
                    }));
                    keys.sort_unstable();
                    merged.clear();
                    let mut i = 0;
                    for &k in &keys {
                        let e = entering[(k & 0xFFFF_FFFF) as usize];
                        while i < active.len() && active[i].x <= e.x {
                            merged.push(active[i]);
                            i += 1;
                        }
                        merged.push(e);
                    }
                    merged.extend_from_slice(&active[i..]);
                    std::mem::swap(&mut active, &mut merged);
                }
                // The spans: between consecutive crossings, the polygons whose flag is on.
                cur.clear();
                cur_sets.clear();
                let mut p = 0usize;
                let mut i = 0;
                while i < active.len() {
                    let x = active[i].x;
                    while i < active.len() && active[i].x == x {
                        let a = &active[i];
                        match set.iter().position(|&q| q == a.poly) {
                            Some(k) => {
                                wind[k] += i32::from(a.wind);
                                if wind[k] == 0 {
                                    set.swap_remove(k);
                                    wind.swap_remove(k);
                                }
                            }
                            None => {
                                set.push(a.poly);
                                wind.push(i32::from(a.wind));
                            }
                        }
                        if a.multi {
                            match many.iter_mut().find(|m| m.0 == a.poly) {
                                Some(m) => m.1 += 1,
                                None => many.push((a.poly, 1)),
                            }
                        }
                        i += 1;
                    }
                    if set.is_empty() || i == active.len() {
                        continue;
                    }
                    let (sx0, sx1) = (x.max(0), (active[i].x - 1).min(i64::from(w) - 1));
                    if sx0 > sx1 {
                        continue;
                    }
                    let (sx0, sx1) = (sx0 as u32, sx1 as u32);
                    c.spans += 1;
                    if set.len() == 1 {
                        fill_one(&band[set[0] as usize], sx0, sx1, y, range, out);
                        continue;
                    }
                    if sx1 - sx0 < SHORT_SPAN {
                        // A short span: each centre decides (what the search below ends in,
                        // with no proof to build), leaving no run for the next row's
                        // coherence.
                        for x in sx0..=sx1 {
                            if let Some((b, k)) = nearest_at(band, &set, x, y, range, &mut c) {
                                out.put(x, y, band[b as usize].face, k);
                            }
                        }
                        continue;
                    }
                    // Scanline coherence: the previous row's winner over the same set.
                    sorted.clear();
                    for &q in &set {
                        // Insertion: the set is small.
                        let mut k = sorted.len();
                        sorted.push(q);
                        while k > 0 && sorted[k - 1] > q {
                            sorted[k] = sorted[k - 1];
                            k -= 1;
                        }
                        sorted[k] = q;
                    }
                    while p < prev.len() && prev[p].x1 < sx0 {
                        p += 1;
                    }
                    let hint = prev[p..]
                        .iter()
                        .take_while(|d| d.x0 <= sx1)
                        .find(|d| {
                            let s = &prev_sets[d.set.0 as usize..(d.set.0 + d.set.1) as usize];
                            s.len() == sorted.len() && s.iter().zip(&sorted).all(|(a, b)| a == b)
                        })
                        .map(|d| d.winner);
                    let winner = match hint {
                        Some(b) if dominates(band, &set, b, sx0, sx1, y, &mut c) => {
                            c.reuses += 1;
                            fill_winner(band, &set, b, sx0, sx1, y, range, out, &mut c).then_some(b)
                        }
                        _ => resolve_span(band, &set, sx0, sx1, y, range, out, &mut c),
                    };
                    if let Some(b) = winner {
                        cur.push(Done {
                            x0: sx0,
                            x1: sx1,
                            set: (cur_sets.len() as u32, sorted.len() as u32),
                            winner: b,
                        });
                        cur_sets.extend_from_slice(&sorted);
                    }
                }
                // Count the polygons with more than two edges on this row (concave ones
                // scanned whole). Every closed outline's windings sum to zero along a row, so
                // the set is empty here; cleared all the same, so nothing carries over.
                c.many_edge_rows += many.iter().filter(|m| m.1 > 2).count() as u64;
                many.clear();
                set.clear();
                wind.clear();
                // Step every edge to the next row, drop those that end here, and sort the
                // rest by x again (insertion: the order mostly holds), in one pass.
                let mut n = 0;
                for i in 0..active.len() {
                    let mut a = active[i];
                    a.step();
                    if a.y1 > y {
                        let mut j = n;
                        while j > 0 && active[j - 1].x > a.x {
                            active[j] = active[j - 1];
                            j -= 1;
                        }
                        active[j] = a;
                        n += 1;
                    }
                }
                active.truncate(n);
                c.updates += n as u64;
                std::mem::swap(&mut prev, &mut cur);
                std::mem::swap(&mut prev_sets, &mut cur_sets);
            }
            c
        });
        let mut report = Report::default();
        report.add("polygons", polys.len() as u64);
        report.add("whole_faces", tables.whole_faces);
        report.add("backfaces_culled", tables.backfaces_culled);
        report.add("edges", tables.edge_count);
        report.add("active_edge_updates", c.updates);
        report.add("spans", c.spans);
        report.add("depth_comparisons", c.comparisons);
        report.add("penetration_splits", c.splits);
        report.add("coherent_reuses", c.reuses);
        report.add("many_edge_rows", c.many_edge_rows);
        Rendered { visible, report }
    }
}

/// True when polygon `a` is nearer than `b` at a pixel, by nearness `ka`, `kb` (ties: the
/// smaller scene triangle index).
#[inline]
fn beats(ka: f64, a: &Poly, kb: f64, b: &Poly) -> bool {
    ka > kb || (ka == kb && a.key < b.key)
}

/// Fills pixels `x0..=x1` of scanline `y` with the one polygon `p`.
#[inline]
fn fill_one(p: &Poly, x0: u32, x1: u32, y: u32, (kmin, kmax): (f64, f64), out: &mut BandOut<'_>) {
    for x in x0..=x1 {
        let k = p.plane.at_centre(x, y);
        if k >= kmin && k <= kmax {
            out.put(x, y, p.face, k);
        }
    }
}

/// Is polygon `b` of `set` nearer than every other one at every centre of `x0..=x1` on row
/// `y`? Shown from both ends with the rounding of the evaluations to spare: the difference
/// of two planes is affine along the row, and each evaluation is within 3 ulp of its terms'
/// magnitude, so a difference above 16 ulp of the largest magnitude at both ends leaves it
/// positive, as evaluated, at every centre between.
fn dominates(band: &[Poly], set: &[u32], b: u32, x0: u32, x1: u32, y: u32, c: &mut Counts) -> bool {
    let pb = &band[b as usize].plane;
    let mag = |p: &ScreenPlane, x: u32| {
        p.a.abs() * (f64::from(x) + 0.5) + p.b.abs() * (f64::from(y) + 0.5) + p.c.abs()
    };
    let ends = [x0, x1].map(|x| (x, pb.at_centre(x, y), mag(pb, x)));
    set.iter().filter(|&&i| i != b).all(|&i| {
        let pt = &band[i as usize].plane;
        ends.iter().all(|&(x, kb, mb)| {
            c.comparisons += 1;
            kb - pt.at_centre(x, y) > 16.0 * f64::EPSILON * mb.max(mag(pt, x))
        })
    })
}

/// The nearest of `set` at pixel `(x, y)` among those whose nearness there is in range.
fn nearest_at(
    band: &[Poly],
    set: &[u32],
    x: u32,
    y: u32,
    (kmin, kmax): (f64, f64),
    c: &mut Counts,
) -> Option<(u32, f64)> {
    let mut best: Option<(u32, f64)> = None;
    for &i in set {
        let t = &band[i as usize];
        let k = t.plane.at_centre(x, y);
        c.comparisons += 1;
        if k >= kmin && k <= kmax && best.is_none_or(|(b, kb)| beats(k, t, kb, &band[b as usize])) {
            best = Some((i, k));
        }
    }
    best
}

/// Fills pixels `x0..=x1` of row `y` with polygon `b`, known to be nearest there; a pixel
/// where its nearness is out of range takes the nearest in range. True when `b` was put at
/// every pixel.
#[allow(clippy::too_many_arguments)]
fn fill_winner(
    band: &[Poly],
    set: &[u32],
    b: u32,
    x0: u32,
    x1: u32,
    y: u32,
    range: (f64, f64),
    out: &mut BandOut<'_>,
    c: &mut Counts,
) -> bool {
    let tb = &band[b as usize];
    let mut all = true;
    for px in x0..=x1 {
        let k = tb.plane.at_centre(px, y);
        if k >= range.0 && k <= range.1 {
            out.put(px, y, tb.face, k);
        } else {
            all = false;
            if let Some((i, k)) = nearest_at(band, set, px, y, range, c) {
                out.put(px, y, band[i as usize].face, k);
            }
        }
    }
    all
}

/// Fills pixels `x0..=x1` of scanline `y`, where the polygons `set` (indices into `band`)
/// have their flags on, with the nearest at each centre. Returns the winner when one
/// polygon was nearest over the whole span.
///
/// From each pixel `x` the nearest `b` there is found by evaluating every plane as the
/// z-buffer does; the first pixel where another plane may overtake it is estimated from the
/// two lines' crossing, and `b` is proved nearest up to the pixel before ([`dominates`]),
/// the run halved until the proof holds (near a crossing, within the rounding of the
/// evaluations, down to single pixels, each settled by evaluation).
#[allow(clippy::too_many_arguments)]
fn resolve_span(
    band: &[Poly],
    set: &[u32],
    x0: u32,
    x1: u32,
    y: u32,
    range: (f64, f64),
    out: &mut BandOut<'_>,
    c: &mut Counts,
) -> Option<u32> {
    // The last run's winner, and whether one polygon was put at every pixel so far.
    let mut last: Option<u32> = None;
    let mut single = true;
    let mut x = x0;
    while x <= x1 {
        let Some((b, kb)) = nearest_at(band, set, x, y, range, c) else {
            single = false;
            x += 1;
            continue;
        };
        if last.is_some_and(|l| l != b) {
            c.splits += 1;
            single = false;
        }
        last = Some(b);
        let tb = &band[b as usize];
        // Most spans have no crossing: b proved nearest over the rest of the span.
        if x < x1 && dominates(band, set, b, x, x1, y, c) {
            if !fill_winner(band, set, b, x, x1, y, range, out, c) {
                single = false;
            }
            break;
        }
        // The first pixel after x where another plane may overtake b's: from the crossing
        // of the two lines along the scanline.
        let mut next = x1 + 1;
        for &i in set {
            if i == b {
                continue;
            }
            let t = &band[i as usize];
            let slope = t.plane.a - tb.plane.a;
            if slope.is_nan() || slope <= 0.0 {
                continue; // does not gain on b to the right (the proof below checks)
            }
            let at = t.plane.at_centre(x, y) - kb;
            // at <= 0 (b is nearest at x); at(x*) = 0 at x* = x + 0.5 - at / slope.
            let guess = f64::from(x) + (-at / slope).ceil();
            if guess.is_finite() {
                next = next.min(guess.clamp(f64::from(x + 1), f64::from(next)) as u32);
            }
        }
        // b nearest on x..=e, proved; halved until it is.
        let mut e = next - 1;
        while e > x && !dominates(band, set, b, x, e, y, c) {
            e = x + (e - x) / 2;
        }
        if e == x {
            out.put(x, y, tb.face, kb);
        } else if !fill_winner(band, set, b, x, e, y, range, out, c) {
            single = false;
        }
        x = e + 1;
    }
    if single { last } else { None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    fn zbuffer(view: &View<'_>) -> Rendered {
        ZBuffer {
            cull_backfaces: false,
            ..ZBuffer::default()
        }
        .render(view)
    }

    #[test]
    fn equals_the_zbuffer_bit_for_bit() {
        for case in testkit::scenes::suite(80, 64) {
            let view = case.shot.view().unwrap();
            let z = zbuffer(&view);
            let s = Scanline.render(&view);
            // Face ids and depths bit for bit (polygons scanned whole have no triangle ids).
            assert_eq!(s.visible.ids(), z.visible.ids(), "{}", case.name);
            let bits = |v: &raster_core::VisibleSet| {
                v.depth()
                    .as_slice()
                    .iter()
                    .map(|d| d.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&s.visible), bits(&z.visible), "{}", case.name);
            // Culling where it is exact (against a z-buffer that culls nothing).
            if case.name == "platonic-solids" {
                assert!(
                    s.report.get("backfaces_culled").unwrap() > 0,
                    "{}",
                    s.report
                );
            }
            // Spans long enough for the search reuse the row above's winner.
            if case.name == "cornell-box" {
                assert!(s.report.get("coherent_reuses").unwrap() > 0, "{}", s.report);
            }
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

    /// A seeded generator (splitmix64), so every run tests the same cases.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// A snapped coordinate in `[0, n)` pixels, often on the grid of pixel centres and
        /// of pixel edges (where the top-left rule decides).
        fn coord(&mut self, n: i64) -> i64 {
            let base = (self.next() % n as u64) as i64 * ONE;
            match self.next() % 4 {
                0 => base + HALF,
                1 => base,
                _ => base + (self.next() % ONE as u64) as i64,
            }
        }
    }

    /// Per row of an image `w` x `h`, the pixels the edges `edges` (all of one polygon)
    /// cover by the non-zero rule, scanned as the method scans them.
    fn scan(edges: &[Edge], w: u32, h: u32) -> Vec<bool> {
        let mut cov = vec![false; (w * h) as usize];
        let mut active: Vec<Active> = Vec::new();
        for y in 0..h {
            active.retain(|a| a.y1 >= y);
            active.extend(
                edges
                    .iter()
                    .filter(|e| e.y0 == y)
                    .map(|e| Active::enter(e, y)),
            );
            active.sort_by_key(|a| a.x);
            let mut wind = 0;
            for (i, a) in active.iter().enumerate() {
                wind += i32::from(a.wind);
                let end = active.get(i + 1).map_or(i64::from(w), |b| b.x);
                if wind != 0 {
                    for x in a.x.max(0)..end.min(i64::from(w)) {
                        cov[(y * w) as usize + x as usize] = true;
                    }
                }
            }
            for a in &mut active {
                a.step();
            }
        }
        cov
    }

    fn edges_of(pts: &[[i64; 2]], h: u32) -> Vec<Edge> {
        (0..pts.len())
            .filter_map(|i| Edge::new(pts[i], pts[(i + 1) % pts.len()], h))
            .collect()
    }

    #[test]
    fn edge_stepping_is_the_edge_function_at_every_scanline() {
        // Random snapped edges: at every row the stepped crossing pixel is the first centre
        // on or right of the edge, decided by the exact edge function.
        let mut rng = Rng(21);
        for _ in 0..2000 {
            let (a, b) = (
                [rng.coord(64), rng.coord(64)],
                [rng.coord(64), rng.coord(64)],
            );
            let Some(e) = Edge::new(a, b, 64) else {
                continue;
            };
            let (top, bot) = if a[1] < b[1] { (a, b) } else { (b, a) };
            let mut act = Active::enter(&e, e.y0);
            for y in e.y0..=e.y1 {
                let cy = i64::from(y) * ONE + HALF;
                assert!(top[1] <= cy && cy < bot[1]);
                // Side of centre (cx, cy) against the edge from top to bot: > 0 right of it.
                let side =
                    |cx: i64| (bot[1] - top[1]) * (cx - top[0]) - (bot[0] - top[0]) * (cy - top[1]);
                let k = act.x;
                assert!(side(k * ONE + HALF) >= 0, "{a:?} {b:?} row {y}");
                assert!(side((k - 1) * ONE + HALF) < 0, "{a:?} {b:?} row {y}");
                act.step();
            }
        }
    }

    #[test]
    fn polygon_coverage_is_its_triangles_coverage() {
        // Random star-shaped polygons (concave ones among them, vertices often on the
        // half-pixel grid) and their fans from the kernel vertex: the outline scanned whole
        // covers exactly the centres the fan's triangles cover by the z-buffer's top-left
        // rule, each once.
        let (w, h) = (40u32, 40u32);
        let mut rng = Rng(7);
        let mut concave = 0;
        for _ in 0..300 {
            let n = 4 + (rng.next() % 6) as usize;
            let c = [rng.coord(4) + 18 * ONE, rng.coord(4) + 18 * ONE];
            let mut ang: Vec<f64> = (0..n - 1)
                .map(|_| (rng.next() % 10_000) as f64 / 10_000.0 * 3.0)
                .collect();
            ang.sort_by(f64::total_cmp);
            let mut pts = vec![c];
            for a in ang {
                let r = (2 + rng.next() % 16) as f64 * ONE as f64;
                let mut p = [
                    c[0] + snap(r * a.cos() / ONE as f64),
                    c[1] + snap(r * a.sin() / ONE as f64),
                ];
                if rng.next().is_multiple_of(2) {
                    // On the half-pixel grid: edges through centres, where the top-left
                    // rule decides.
                    p = p.map(|v| (v + HALF / 2).div_euclid(HALF) * HALF);
                }
                pts.push(p);
            }
            let fan: Vec<[[i64; 2]; 3]> =
                (1..n - 1).map(|i| [pts[0], pts[i], pts[i + 1]]).collect();
            let signs: Vec<i64> = fan
                .iter()
                .map(|&t| area2(t).signum())
                .filter(|&s| s != 0)
                .collect();
            if !signs.windows(2).all(|s| s[0] == s[1]) {
                continue; // snapping folded the fan: such a polygon is never scanned whole
            }
            if (1..n).any(|i| {
                let (p, q, r) = (pts[i - 1], pts[i], pts[(i + 1) % n]);
                area2([p, q, r]).signum() * signs.first().copied().unwrap_or(0) < 0
            }) {
                concave += 1;
            }
            let cov = scan(&edges_of(&pts, h), w, h);
            let tris: Vec<_> = fan
                .iter()
                .filter_map(|&t| raster_core::raster::SnappedTriangle::new(t, w, h).ok())
                .collect();
            for y in 0..h {
                for x in 0..w {
                    let n_cov = tris.iter().filter(|t| t.covers(x, y)).count();
                    assert!(n_cov <= 1, "centre ({x}, {y}) covered twice: {pts:?}");
                    assert_eq!(cov[(y * w + x) as usize], n_cov == 1, "({x}, {y}): {pts:?}");
                }
            }
        }
        assert!(concave > 50, "{concave} concave cases");
    }

    #[test]
    fn concave_faces_are_scanned_whole() {
        // A comb (a concave planar face) facing the eye: one polygon, with more than two
        // active edges on its teeth's rows, and still the z-buffer's visible set.
        use raster_core::glam::{DVec3, Vec3};
        use raster_core::{Camera, Material, Projection, SceneBuilder, Shot};
        let mut b = SceneBuilder::new();
        let m = b.material(Material::default());
        // The eye at the origin looking down -z: the comb's plane z = -4 has the same
        // nearness plane, bit for bit, in each of its triangles.
        let comb = [
            [-2.0, -2.0],
            [2.0, -2.0],
            [2.0, 2.0],
            [1.0, 2.0],
            [1.0, 0.0],
            [0.0, 0.0],
            [0.0, 2.0],
            [-1.0, 2.0],
            [-1.0, 0.0],
            [-2.0, 0.0],
        ];
        let ids: Vec<u32> = comb
            .iter()
            .map(|p| b.position(Vec3::new(p[0], p[1], -4.0)))
            .collect();
        b.face(&ids, m);
        // A tilted quad poking through the comb's notches.
        let back = [
            [-3.0, -1.0, -5.0],
            [3.0, -1.0, -5.0],
            [3.0, 1.0, -3.0],
            [-3.0, 1.0, -3.0],
        ]
        .map(|p| b.position(Vec3::from(p)));
        b.face(&back, m);
        let camera = Camera::new(
            DVec3::ZERO,
            DVec3::NEG_Z,
            DVec3::Y,
            Projection::Perspective { fovy_deg: 90.0 },
            1.0,
            16.0,
        )
        .unwrap();
        let shot = Shot {
            scene: b.build().unwrap(),
            camera,
            width: 64,
            height: 64,
        };
        let view = shot.view().unwrap();
        let r = Scanline.render(&view);
        assert!(r.report.get("whole_faces").unwrap() >= 1, "{}", r.report);
        assert!(r.report.get("many_edge_rows").unwrap() > 0, "{}", r.report);
        let z = zbuffer(&view);
        assert_eq!(r.visible.ids(), z.visible.ids());
    }

    #[test]
    fn planes_within_rounding_of_each_other_pick_the_zbuffer_winner() {
        // Pairs of overlapping triangles whose planes differ by a few ulp (the same plane
        // through different, slightly moved vertices): which is nearer flips from pixel to
        // pixel with the rounding of the evaluations, and each pixel must take the z-buffer's
        // winner (the crossing estimate alone once picked the other one, on bunny_res3).
        use raster_core::glam::{DVec3, Vec3};
        use raster_core::{Camera, Material, Projection, SceneBuilder, Shot};
        let mut rng = Rng(11);
        let mut unit = || (rng.next() % 1_000_000) as f32 / 1_000_000.0;
        for case in 0..12 {
            let mut b = SceneBuilder::new();
            let m = b.material(Material::default());
            let (nx, ny) = (unit() - 0.5, unit() - 0.5);
            let plane = |x: f32, y: f32| Vec3::new(x, y, -3.0 + nx * x + ny * y);
            for _ in 0..2 {
                let mut ids = [0u32; 3];
                for (k, id) in ids.iter_mut().enumerate() {
                    let a = k as f32 * 2.1 + unit() * 0.3;
                    let r = 1.5 + unit() * 0.5;
                    let p = plane(r * a.cos() + unit() * 0.1, r * a.sin() + unit() * 0.1);
                    // A few ulp off the plane.
                    *id = b.position(p + Vec3::new(0.0, 0.0, (unit() - 0.5) * 1e-6));
                }
                b.face(&ids, m);
            }
            let camera = Camera::new(
                DVec3::new(0.3, 0.2, 1.0),
                DVec3::new(0.0, 0.0, -3.0),
                DVec3::Y,
                Projection::Perspective { fovy_deg: 60.0 },
                0.5,
                20.0,
            )
            .unwrap();
            let shot = Shot {
                scene: b.build().unwrap(),
                camera,
                width: 96,
                height: 96,
            };
            let view = shot.view().unwrap();
            let z = zbuffer(&view);
            let r = Scanline.render(&view);
            assert_eq!(r.visible.ids(), z.visible.ids(), "case {case}");
        }
    }

    #[test]
    fn same_result_for_any_thread_count() {
        let case = testkit::scenes::suite(96, 80).into_iter().next().unwrap();
        let view = case.shot.view().unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let a = one.install(|| Scanline.render(&view));
        let b = Scanline.render(&view);
        assert_eq!(a.visible, b.visible);
        assert_eq!(a.report.to_string(), b.report.to_string());
    }
}
