//! Appel's hidden-line method (Appel 1967, "The notion of quantitative invisibility and the
//! machine rendering of solids"): the quantitative invisibility (QI) of a point is the number
//! of surface layers between it and the eye; a line is visible where its QI is zero. The QI
//! of one starting point per connected graph of drawn edges is counted directly (the faces a
//! ray from the eye meets before the point, watertight ray tests on the view's BVH); it is
//! then carried along each edge, changing only where the edge passes behind a contour edge in
//! the image (by the number of layers that edge folds or ends: -2, -1, +1, +2) or pierces a
//! face (interpenetration: +1 or -1), and from edge to edge at shared vertices, corrected by
//! the faces around the vertex that cover one edge's start and not the other's. An
//! intersection line starts from its middle (its ends lie on edges of its two faces).
//!
//! Contour edges are the edges of the triangulation whose triangles lie on the same side of
//! the edge in the image (silhouettes of closed meshes, folds, including the diagonals of
//! faces that are not planar), boundary edges and non-manifold edges: crossing one from its
//! left to its right changes the QI by the number of its triangles on the right minus those
//! on the left. Lines where faces interpenetrate are computed
//! ([`crate::lines::intersection_lines`]) and drawn, each with its own starting point.
//!
//! Robustness: every side is an exact predicate on view-space positions (`orient3d` through
//! the eye for perspective views, `orient2d` for orthographic ones); a contour end lying
//! exactly on a line's image, or a line end exactly on a contour's, is moved to one side by
//! a fixed rule (simulation of simplicity), so that a line through a contour vertex is
//! counted as crossing the chain once or not at all, never twice; whether a contour passes in
//! front of the line where their images cross is an exact predicate too (the sign of
//! `orient3d(a, b, x, y)` against that of the eye, `Prep::contour_in_front`), so it agrees
//! with the exact side tests of the piercings even where the two meet in space within
//! rounding (a flat fold of the beetle's mesh, crossed within 2e-20 of its depth, once gave
//! a QI inconsistency with depths compared in f64); only an exact tie falls back to
//! comparing the f64 depths of the crossing points, whose errors move a cut along the line
//! by rounding. Whether a line pierces a face is exact as well (`Prep::pierce`: the ends'
//! sides of its plane and the segment's side of each of its edges, `orient3d`), ends
//! included, with an end lying on the plane counted on the eye's side (a vertex 1e-15 off a
//! face inside its image, at 1e6 from the origin, once gave an inconsistency when piercings
//! within 1e-9 of a line's ends were left out); only a segment meeting an edge of the face
//! exactly is left to the watertight test, which gives it to one face of that edge. Where two paths reach a vertex with different QI the counter
//! `qi_inconsistencies` says so, and verify and stress fail where it is not zero: it is zero
//! on every scene of the suite and of ../shared/models.
//!
//! Domain: every vertex beyond the near plane (the near plane would cut faces into new
//! contours). Cost: O(n) set-up for n triangles (each triangle's image orientation once, the
//! triangulation's edges bucketed by vertex, a uniform grid of the triangles' view-space
//! boxes), then per line the contour edges whose image boxes meet its own (a uniform grid of
//! the image) and, for the faces it pierces, watertight segment tests on the triangles whose
//! boxes meet its own (the view-space grid, or the view's BVH for a line whose box spans many
//! cells: the same hits either way), and O(log n) ray queries per start. Ties and degenerate input: faces seen edge-on cover nothing and
//! fold nothing; zero-length lines in the image are dropped.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use raster_core::predicates::{orient2d, orient3d};
use raster_core::ray::WatertightRay;
use raster_core::{
    BACKGROUND, Domain, EdgeSelection, HiddenLine, Interval, LineKind, Rect, RenderedLines, Report,
    Requirement, Side, View, VisibleLines,
};

use crate::lines::{Line, edge_lines, intersection_lines, pieces, pieces_into};

/// Appel's quantitative invisibility.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Appel {
    /// Which edges to draw.
    pub edges: EdgeSelection,
}

/// A contour edge in the view.
struct Contour {
    ends: [u32; 2],
    /// Its faces (the first two).
    faces: [u32; 2],
    /// QI change crossing it from its left to its right.
    jump: i64,
    depth: Interval,
    rect: Rect,
}

/// What every line's walk needs, prepared once per view.
struct Prep<'v> {
    view: &'v View<'v>,
    vp: &'v [DVec3],
    perspective: bool,
    contours: Vec<Contour>,
    grid: Grid,
    /// Triangles around each vertex (CSR).
    vt_start: Vec<u32>,
    vt: Vec<u32>,
    /// The image orientation of each triangle as wound ([`Prep::side`] of its third vertex
    /// against its first two; the same for every rotation of its vertices).
    tri_side: Vec<Side>,
    /// The triangles' boxes in a grid, for the faces a line pierces.
    pierce: TriGrid,
}

/// A uniform grid of the view-space triangles' boxes (padded far beyond the rounding of the
/// watertight triangle test), for segment queries: every triangle that the test reports a hit
/// on has a box meeting the segment's, so a query finds what a BVH query would.
struct TriGrid {
    lo: DVec3,
    inv_cell: f64,
    dims: [i64; 3],
    pad: f64,
    /// Padded box of each triangle.
    boxes: Vec<(DVec3, DVec3)>,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl TriGrid {
    /// The most cells one segment query visits.
    const MAX_CELLS: i64 = 512;

    fn new(tris: &[[u32; 3]], vp: &[DVec3]) -> TriGrid {
        let n = tris.len();
        // Far beyond the test's few ulps of the coordinates' magnitude.
        let size = vp.iter().fold(0.0f64, |m, p| m.max(p.abs().max_element()));
        let pad = 1e-9 * size;
        let boxes: Vec<(DVec3, DVec3)> = tris
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|i| vp[i as usize]);
                (
                    p.min(q).min(r) - DVec3::splat(pad),
                    p.max(q).max(r) + DVec3::splat(pad),
                )
            })
            .collect();
        let (lo, hi) = boxes.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(l, h), b| (l.min(b.0), h.max(b.1)),
        );
        let mut g = TriGrid {
            lo: if n == 0 { DVec3::ZERO } else { lo },
            inv_cell: 0.0,
            dims: [1; 3],
            pad,
            boxes,
            start: vec![0; 2],
            items: Vec::new(),
        };
        if n == 0 || !(hi - lo).is_finite() {
            g.lo = DVec3::ZERO;
            g.start = vec![0, n as u32];
            g.items = (0..n as u32).collect();
            return g;
        }
        let mean = g
            .boxes
            .iter()
            .map(|b| (b.1 - b.0).max_element())
            .sum::<f64>()
            / n as f64;
        let ext = hi - lo;
        let diag = ext.max_element().max(f64::MIN_POSITIVE);
        let mut cell = mean.max(diag / 256.0);
        // Grow the cells until the cells and the insertions stay within a few per triangle.
        loop {
            g.inv_cell = 1.0 / cell;
            g.dims = [ext.x, ext.y, ext.z].map(|e| ((e * g.inv_cell).floor() as i64 + 1).max(1));
            let cells = g.dims.iter().product::<i64>() as f64;
            let total: f64 = g
                .boxes
                .iter()
                .map(|b| {
                    let (a, c) = (g.cell_of(b.0), g.cell_of(b.1));
                    ((c[0] - a[0] + 1) * (c[1] - a[1] + 1) * (c[2] - a[2] + 1)) as f64
                })
                .sum();
            if (cells <= 4.0 * n as f64 + 64.0 && total <= 8.0 * n as f64 + 64.0) || cell >= diag {
                break;
            }
            cell *= 2.0;
        }
        let cells = g.dims.iter().product::<i64>() as usize;
        g.start = vec![0; cells + 1];
        for b in &g.boxes {
            let (a, c) = (g.cell_of(b.0), g.cell_of(b.1));
            for z in a[2]..=c[2] {
                for y in a[1]..=c[1] {
                    for x in a[0]..=c[0] {
                        let k = g.index([x, y, z]);
                        g.start[k + 1] += 1;
                    }
                }
            }
        }
        for k in 0..cells {
            g.start[k + 1] += g.start[k];
        }
        let mut fill = g.start.clone();
        g.items = vec![0; g.start[cells] as usize];
        for (t, b) in g.boxes.iter().enumerate() {
            let (a, c) = (g.cell_of(b.0), g.cell_of(b.1));
            for z in a[2]..=c[2] {
                for y in a[1]..=c[1] {
                    for x in a[0]..=c[0] {
                        let k = g.index([x, y, z]);
                        g.items[fill[k] as usize] = t as u32;
                        fill[k] += 1;
                    }
                }
            }
        }
        g
    }

    #[inline]
    fn cell_of(&self, p: DVec3) -> [i64; 3] {
        let q = (p - self.lo) * self.inv_cell;
        let axis = |v: f64, d: i64| -> i64 {
            if v.is_nan() {
                0
            } else {
                (v.floor().clamp(0.0, (d - 1) as f64)) as i64
            }
        };
        [
            axis(q.x, self.dims[0]),
            axis(q.y, self.dims[1]),
            axis(q.z, self.dims[2]),
        ]
    }

    #[inline]
    fn index(&self, c: [i64; 3]) -> usize {
        ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize
    }

    /// Calls `f(triangle, hit)` for every triangle (but those `skip` names) whose padded box
    /// meets the segment's, once each, in no particular order, with `hit` the parameter `t`
    /// where the watertight test of the ray `a + t (b - a)` hits it in `[tmin, tmax]`, if it
    /// does (the hits of [`raster_core::Bvh::all_hits`] with the same ray). Returns false,
    /// having called nothing, when the segment's box spans more than [`TriGrid::MAX_CELLS`]
    /// cells (a long diagonal line: the BVH is the better search).
    fn hits(
        &self,
        [a, b]: [DVec3; 2],
        (tmin, tmax): (f64, f64),
        vertices: impl Fn(u32) -> [DVec3; 3],
        skip: impl Fn(u32) -> bool,
        mut f: impl FnMut(u32, Option<f64>),
    ) -> bool {
        let slo = a.min(b) - DVec3::splat(self.pad);
        let shi = a.max(b) + DVec3::splat(self.pad);
        let (c0, c1) = (self.cell_of(slo), self.cell_of(shi));
        if (c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1) > Self::MAX_CELLS {
            return false;
        }
        let ray = WatertightRay::new(a, b - a);
        for z in c0[2]..=c1[2] {
            for y in c0[1]..=c1[1] {
                for x in c0[0]..=c1[0] {
                    let k = self.index([x, y, z]);
                    for &t in &self.items[self.start[k] as usize..self.start[k + 1] as usize] {
                        let (blo, bhi) = self.boxes[t as usize];
                        let (olo, ohi) = (blo.max(slo), bhi.min(shi));
                        // No overlap, or the pair belongs to another cell (the one holding
                        // the low corner of the overlap).
                        if olo.cmpgt(ohi).any() || self.cell_of(olo) != [x, y, z] || skip(t) {
                            continue;
                        }
                        let [p, q, r] = vertices(t);
                        f(t, ray.intersect(p, q, r, tmin, tmax).map(|h| h.t));
                    }
                }
            }
        }
        true
    }
}

/// A uniform grid of contour boxes over the image (cell lists in CSR form).
struct Grid {
    n: i64,
    lo: DVec2,
    cell: DVec2,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(rects: &[Rect], width: u32, height: u32) -> Grid {
        let n = ((rects.len() as f64).sqrt().ceil() as i64).clamp(1, 256);
        let lo = DVec2::ZERO;
        let cell = DVec2::new(f64::from(width), f64::from(height)) / n as f64;
        let mut g = Grid {
            n,
            lo,
            cell,
            start: vec![0; (n * n) as usize + 1],
            items: Vec::new(),
        };
        let ranges: Vec<(i64, i64, i64, i64)> = rects.iter().map(|r| g.range(r)).collect();
        for &(x0, y0, x1, y1) in &ranges {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    g.start[(y * n + x) as usize + 1] += 1;
                }
            }
        }
        for c in 0..(n * n) as usize {
            g.start[c + 1] += g.start[c];
        }
        let mut fill = g.start.clone();
        g.items = vec![0; g.start[(n * n) as usize] as usize];
        for (i, &(x0, y0, x1, y1)) in ranges.iter().enumerate() {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = (y * n + x) as usize;
                    g.items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        g
    }
    fn cell(&self, x: i64, y: i64) -> &[u32] {
        let c = (y * self.n + x) as usize;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
    fn range(&self, r: &Rect) -> (i64, i64, i64, i64) {
        let c = |v: f64, lo: f64, s: f64| {
            let q = ((v - lo) / s).floor();
            if q.is_nan() {
                0
            } else {
                (q.clamp(-1.0, self.n as f64) as i64).clamp(0, self.n - 1)
            }
        };
        (
            c(r.lo.x, self.lo.x, self.cell.x),
            c(r.lo.y, self.lo.y, self.cell.y),
            c(r.hi.x, self.lo.x, self.cell.x),
            c(r.hi.y, self.lo.y, self.cell.y),
        )
    }
}

raster_core::counters! {
    /// Counters.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
    struct Counts {
        lines: u64,
        intersection_lines: u64,
        starts: u64,
        pairs: u64,
        rejected_depth: u64,
        rejected_rect: u64,
        crossing_tests: u64,
        crossings: u64,
        crossings_in_front: u64,
        piercings: u64,
        inconsistent: u64,
        negative: u64,
    }
}

/// The sign of `x`, with zero moved to +1 (the fixed rule for points exactly on a line).
#[inline]
fn perturbed(x: f64) -> i8 {
    if x < 0.0 { -1 } else { 1 }
}

impl<'v> Prep<'v> {
    fn new(view: &'v View<'v>) -> Prep<'v> {
        let scene = view.scene();
        let vp = view.view_positions();
        let perspective = view.camera().is_perspective();
        let tris = scene.triangles();
        let tf = scene.triangle_faces();
        let nv = vp.len();
        let mut prep = Prep {
            view,
            vp,
            perspective,
            contours: Vec::new(),
            grid: Grid::new(&[], view.width(), view.height()),
            vt_start: Vec::new(),
            vt: Vec::new(),
            tri_side: Vec::new(),
            pierce: TriGrid::new(tris, vp),
        };
        prep.tri_side = tris
            .par_iter()
            .map(|t| prep.side(vp[t[0] as usize], vp[t[1] as usize], vp[t[2] as usize]))
            .collect();
        // Every edge of the triangulation with the triangles across it (a face's own
        // diagonals fold too where the face is not planar): the triangles' edges bucketed by
        // their smaller vertex (counting sort), then by the larger one (stable), so that
        // each edge's triangles keep triangle order.
        let mut start = vec![0u32; nv + 1];
        for tri in tris {
            for k in 0..3 {
                let (i, j) = (tri[k], tri[(k + 1) % 3]);
                start[i.min(j) as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        // (larger vertex, triangle, the third vertex's side of the edge smaller -> larger).
        let mut half: Vec<(u32, u32, Side)> = vec![(0, 0, Side::On); start[nv] as usize];
        let mut fill = start.clone();
        for (t, tri) in tris.iter().enumerate() {
            let s = prep.tri_side[t];
            for k in 0..3 {
                let (i, j) = (tri[k], tri[(k + 1) % 3]);
                // (i, j, third) is a rotation of the triangle: its side; (j, i, third) the
                // opposite.
                let side = if i < j { s } else { s.flip() };
                let slot = &mut fill[i.min(j) as usize];
                half[*slot as usize] = (i.max(j), t as u32, side);
                *slot += 1;
            }
        }
        let mut contours: Vec<Contour> = Vec::new();
        for i in 0..nv {
            let bucket = &mut half[start[i] as usize..start[i + 1] as usize];
            bucket.sort_by_key(|h| h.0);
            for list in bucket.chunk_by(|x, y| x.0 == y.0) {
                let j = list[0].0;
                let mut jump = 0i64;
                for &(_, _, s) in list {
                    jump += match s {
                        Side::Back => 1,
                        Side::Front => -1,
                        Side::On => 0,
                    };
                }
                if jump != 0 {
                    let (a, b) = (vp[i], vp[j as usize]);
                    contours.push(Contour {
                        ends: [i as u32, j],
                        faces: [
                            list.first().map_or(BACKGROUND, |x| tf[x.1 as usize]),
                            list.get(1).map_or(BACKGROUND, |x| tf[x.1 as usize]),
                        ],
                        jump,
                        depth: Interval::of([-a.z, -b.z]),
                        rect: Rect::of([view.project(a), view.project(b)]),
                    });
                }
            }
        }
        let rects: Vec<Rect> = contours.iter().map(|c| c.rect).collect();
        prep.grid = Grid::new(&rects, view.width(), view.height());
        prep.contours = contours;
        let mut count = vec![0u32; nv + 1];
        for tri in tris {
            for &v in tri {
                count[v as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            count[v + 1] += count[v];
        }
        let mut fill = count.clone();
        let mut vt = vec![0u32; count[nv] as usize];
        for (t, tri) in tris.iter().enumerate() {
            for &v in tri {
                vt[fill[v as usize] as usize] = t as u32;
                fill[v as usize] += 1;
            }
        }
        prep.vt_start = count;
        prep.vt = vt;
        prep
    }

    /// The side of `x`'s image against the directed image of the line `p -> q`: `Front` on
    /// its left (exact).
    #[inline]
    fn side(&self, p: DVec3, q: DVec3, x: DVec3) -> Side {
        if self.perspective {
            Side::of(orient3d(DVec3::ZERO, p, q, x))
        } else {
            Side::of(orient2d(p.truncate(), q.truncate(), x.truncate()))
        }
    }

    /// Whether contour edge `(c0, c1)` passes in front of line `(a, b)` where their images
    /// cross, decided exactly: the contour meets the plane through the eye and the line
    /// (the view plane of the crossing) at a point `q = x + u (y - x)`, `u > 0`, where `x` is
    /// the end off that plane; `orient3d(a, b, x, z)` is affine in `z` and zero on the line,
    /// so `q` lies on the eye's side of the line, in front of it, exactly when
    /// `orient3d(a, b, x, y)` has the sign of `orient3d(a, b, x, eye)`. For an orthographic
    /// view the eye is a point straight above `a` (`+z`). None where that is degenerate:
    /// both ends in the view plane, or the contour meeting the line in space (a depth tie).
    fn contour_in_front(&self, a: DVec3, b: DVec3, c0: DVec3, c1: DVec3) -> Option<bool> {
        let (x, y) = if self.side(a, b, c0) != Side::On {
            (c0, c1)
        } else if self.side(a, b, c1) != Side::On {
            (c1, c0)
        } else {
            return None;
        };
        let eye = if self.perspective {
            DVec3::ZERO
        } else {
            DVec3::new(a.x, a.y, a.z + a.z.abs().max(1.0))
        };
        let s = Side::of(orient3d(a, b, x, y));
        let e = Side::of(orient3d(a, b, x, eye));
        (s != Side::On && e != Side::On).then_some(s == e)
    }

    /// The signed value behind [`Prep::side`] (its magnitude is used for crossing points).
    #[inline]
    fn side_value(&self, p: DVec3, q: DVec3, x: DVec3) -> f64 {
        if self.perspective {
            orient3d(DVec3::ZERO, p, q, x)
        } else {
            orient2d(p.truncate(), q.truncate(), x.truncate())
        }
    }

    fn triangles_at(&self, v: u32) -> &[u32] {
        &self.vt[self.vt_start[v as usize] as usize..self.vt_start[v as usize + 1] as usize]
    }

    /// Faces meeting the ray from the eye to `p` strictly before it, not in `skip` (a
    /// triangle count: a folded face covers twice).
    fn layers_before(&self, p: DVec3, skip: &dyn Fn(u32) -> bool, margin: f64) -> i64 {
        let bvh = self.view.bvh();
        let mut n = 0i64;
        let mut count = |h: raster_core::Hit, limit: f64| {
            if h.t < limit && !skip(h.face) {
                n += 1;
            }
        };
        if self.perspective {
            bvh.all_hits(DVec3::ZERO, p, 0.0, 1.0, |h| count(h, 1.0 - margin));
        } else {
            let reach = (-self.view.camera().near() - p.z).max(0.0) + 1.0;
            let origin = p + DVec3::Z * reach;
            bvh.all_hits(origin, -DVec3::Z, 0.0, reach, |h| {
                count(h, reach * (1.0 - margin));
            });
        }
        n
    }

    /// Whether the image of `x` lies exactly on the image of an edge of a triangle in front of
    /// it (of `hit` those the ray test reported, or of a contour edge the test may have missed
    /// by the rounding of its shear): where a ray count is not the count of any side of the
    /// point (the closed test counts both triangles at an edge, or a face whose corner or edge
    /// the point only touches), so no start may be counted there. Exact.
    fn on_edge_image(&self, x: DVec3, hit: &[u32], incident: &dyn Fn(&[u32; 2]) -> bool) -> bool {
        let tris = self.view.scene().triangles();
        for &t in hit {
            let [p, q, r] = tris[t as usize].map(|i| self.vp[i as usize]);
            if self.side(p, q, x) == Side::On
                || self.side(q, r, x) == Side::On
                || self.side(r, p, x) == Side::On
            {
                return true;
            }
        }
        let px = self.view.project(x);
        let cell = Rect::of([px, px]);
        let (x0, y0, x1, y1) = self.grid.range(&cell);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                for &ci in self.grid.cell(cx, cy) {
                    let ct = &self.contours[ci as usize];
                    if incident(&ct.ends) || ct.depth.lo > -x.z || !ct.rect.overlaps(&cell) {
                        continue;
                    }
                    let (c0, c1) = (self.vp[ct.ends[0] as usize], self.vp[ct.ends[1] as usize]);
                    if self.side(c0, c1, x) == Side::On {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// [`Prep::layers_before`] with the triangles it counted, and whether the count is
    /// ambiguous ([`Prep::on_edge_image`]).
    fn start_count(
        &self,
        p: DVec3,
        skip: &dyn Fn(u32) -> bool,
        margin: f64,
        incident: &dyn Fn(&[u32; 2]) -> bool,
    ) -> (i64, bool) {
        let bvh = self.view.bvh();
        let mut hit: Vec<u32> = Vec::new();
        let mut count = |h: raster_core::Hit, limit: f64| {
            if h.t < limit && !skip(h.triangle) {
                hit.push(h.triangle);
            }
        };
        if self.perspective {
            bvh.all_hits(DVec3::ZERO, p, 0.0, 1.0, |h| count(h, 1.0 - margin));
        } else {
            let reach = (-self.view.camera().near() - p.z).max(0.0) + 1.0;
            let origin = p + DVec3::Z * reach;
            bvh.all_hits(origin, -DVec3::Z, 0.0, reach, |h| {
                count(h, reach * (1.0 - margin));
            });
        }
        let fragile = self.on_edge_image(p, &hit, incident);
        (hit.len() as i64, fragile)
    }

    /// The QI at the start of `line` from a ray count at an inner point: the middle of the
    /// longest gap between its events where the count is not ambiguous (the middle of the
    /// longest gap if there is none), less the events before it. `skip`: triangles the
    /// count leaves out (those the line lies in).
    fn inner_start(&self, line: &Line, ev: &[(f64, i64)], skip: &dyn Fn(u32) -> bool) -> i64 {
        let mut cuts: Vec<f64> = Vec::with_capacity(ev.len() + 2);
        cuts.push(0.0);
        cuts.extend(ev.iter().map(|e| e.0.clamp(0.0, 1.0)));
        cuts.push(1.0);
        let mut gaps: Vec<(f64, f64)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
        // Longest first; ties in parameter order (a stable sort).
        gaps.sort_by(|x, y| (y.1 - y.0).total_cmp(&(x.1 - x.0)));
        let incident = |e: &[u32; 2]| line.ends.contains(&e[0]) || line.ends.contains(&e[1]);
        let mut first = None;
        for &(lo, hi) in gaps.iter().take(4) {
            for f in [0.5, 0.25, 0.75] {
                let t = lo + (hi - lo) * f;
                if !(t > lo && t < hi) {
                    continue;
                }
                let (n, fragile) = self.start_count(line.at(t), skip, 1e-9, &incident);
                let before: i64 = ev.iter().filter(|e| e.0 < t).map(|e| e.1).sum();
                if !fragile {
                    return n - before;
                }
                first.get_or_insert(n - before);
            }
        }
        first.unwrap_or_else(|| {
            let (n, _) = self.start_count(line.at(0.5), skip, 1e-9, &incident);
            n - ev.iter().filter(|e| e.0 < 0.5).map(|e| e.1).sum::<i64>()
        })
    }

    /// The triangles around mesh vertex `v` (but those holding the edge itself) that cover the
    /// start of the edge from `v` towards `w`: `w`'s direction strictly inside the triangle's
    /// corner at `v` in the image, and `w` strictly behind the triangle's plane.
    fn cover_at(&self, v: u32, w: u32) -> i64 {
        let tris = self.view.scene().triangles();
        let (pv, pw) = (self.vp[v as usize], self.vp[w as usize]);
        let mut n = 0i64;
        for &t in self.triangles_at(v) {
            let tri = tris[t as usize];
            if tri.contains(&w) {
                continue;
            }
            let k = tri
                .iter()
                .position(|&x| x == v)
                .expect("triangle holds its vertex");
            let (p, q) = (
                self.vp[tri[(k + 1) % 3] as usize],
                self.vp[tri[(k + 2) % 3] as usize],
            );
            // `(pv, p, q)` is a rotation of the triangle: its side, and `(pv, q, p)` the
            // opposite.
            let s_q = self.tri_side[t as usize];
            if s_q == Side::On || self.side(pv, p, pw) != s_q || self.side(pv, q, pw) != s_q.flip()
            {
                continue;
            }
            // Which way the triangle faces the eye: its plane against the eye, the image
            // orientation reversed (perspective: `orient3d(pv, p, q, eye)` is
            // `-orient3d(eye, pv, p, q)`), or the image orientation itself (orthographic).
            let eye = if self.perspective { s_q.flip() } else { s_q };
            debug_assert_eq!(eye, self.view.anchor_facing([pv, p, q]));
            let sw = Side::of(orient3d(pv, p, q, pw));
            if eye != Side::On && sw != Side::On && sw != eye {
                n += 1;
            }
        }
        n
    }

    /// The QI changes along `line` (parameter, change), sorted by parameter. Contour edges
    /// sharing an end with the line are skipped (their effect is the vertex rule's), and so
    /// are the edges of an intersection line's own faces (it ends on them).
    fn events(&self, line: &Line, c: &mut Counts, seen: &mut Vec<u32>) -> Vec<(f64, i64)> {
        let (a, b) = (line.a, line.b);
        // An intersection line ends on edges of its own two faces.
        let edges_of_own = |ct: &Contour| {
            line.kind == LineKind::Intersection && ct.faces.iter().any(|f| line.faces.contains(f))
        };
        let mut ev = Vec::new();
        let rect = Rect::of([self.view.project(a), self.view.project(b)]);
        let depth = Interval::of([-a.z, -b.z]);
        let (x0, y0, x1, y1) = self.grid.range(&rect);
        seen.clear();
        for y in y0..=y1 {
            for x in x0..=x1 {
                seen.extend_from_slice(self.grid.cell(x, y));
            }
        }
        seen.sort_unstable();
        seen.dedup();
        for &ci in seen.iter() {
            let ct = &self.contours[ci as usize];
            if line.ends.contains(&ct.ends[0]) || line.ends.contains(&ct.ends[1]) {
                continue;
            }
            c.pairs += 1;
            if ct.depth.lo >= depth.hi {
                c.rejected_depth += 1;
                continue;
            }
            if !ct.rect.overlaps(&rect) {
                c.rejected_rect += 1;
                continue;
            }
            let (c0, c1) = (self.vp[ct.ends[0] as usize], self.vp[ct.ends[1] as usize]);
            c.crossing_tests += 1;
            let (d0, d1) = (self.side_value(a, b, c0), self.side_value(a, b, c1));
            if perturbed(d0) == perturbed(d1) {
                continue;
            }
            let (da, db) = (self.side_value(c0, c1, a), self.side_value(c0, c1, b));
            let (sa, sb) = (perturbed(da), perturbed(db));
            if sa == sb {
                continue;
            }
            if edges_of_own(ct) {
                continue;
            }
            c.crossings += 1;
            let t = if da == db {
                0.5
            } else {
                (da / (da - db)).clamp(0.0, 1.0)
            };
            let u = if d0 == d1 {
                0.5
            } else {
                (d0 / (d0 - d1)).clamp(0.0, 1.0)
            };
            let in_front = self.contour_in_front(a, b, c0, c1).unwrap_or_else(|| {
                let p = line.at(t);
                let q = c0 + (c1 - c0) * u;
                -q.z < -p.z
            });
            if in_front {
                c.crossings_in_front += 1;
                // From a's side to b's: left (Front, +1) to right is +jump.
                ev.push((t, if sa > 0 { ct.jump } else { -ct.jump }));
            }
        }
        // Faces the line passes through: not its own two (an intersection line lies in
        // them), not triangles at its end vertices (a segment from a triangle's corner meets
        // its plane only there).
        let tris = self.view.scene().triangles();
        let tf = self.view.scene().triangle_faces();
        let skip = |t: u32| -> bool {
            if line.kind == LineKind::Intersection {
                return line.faces.contains(&tf[t as usize]);
            }
            let t = tris[t as usize];
            t.contains(&line.ends[0]) || t.contains(&line.ends[1])
        };
        let vertices = |t: u32| tris[t as usize].map(|i| self.vp[i as usize]);
        let mut pierced = |t: u32, hit: Option<f64>| {
            let tri = vertices(t);
            // Which way the triangle faces the eye (`View::anchor_facing`), from its image
            // orientation as in `cover_at`.
            let s = self.tri_side[t as usize];
            let eye = if self.perspective { s.flip() } else { s };
            debug_assert_eq!(eye, self.view.anchor_facing(tri));
            if eye == Side::On {
                return;
            }
            if let Some(e) = Self::pierce(a, b, tri, eye, hit) {
                c.piercings += 1;
                ev.push(e);
            }
        };
        // Candidates a little beyond the ends: whether a triangle is pierced there is the
        // exact test's to say.
        let range = (-1e-9, 1.0 + 1e-9);
        if !self
            .pierce
            .hits([a, b], range, vertices, skip, &mut pierced)
        {
            self.view.bvh().all_hits(a, b - a, range.0, range.1, |h| {
                if !skip(h.triangle) {
                    pierced(h.triangle, Some(h.t));
                }
            });
        }
        ev.sort_by(|x, y| x.0.total_cmp(&y.0));
        ev
    }

    /// Where segment `a`-`b` passes through triangle `tri` (facing the eye on side `eye` of
    /// its plane) and the QI change there, decided exactly: the ends on opposite sides of the
    /// plane (`orient3d`), an end on the plane counted on the eye's side (a vertex lying on
    /// a face is in front of it, for every line that meets there: the same rule as the ray
    /// counts, which leave out a face at the point itself), and the crossing inside the
    /// triangle (the segment's side of each of its edges, `orient3d(a, b, p, q)`, the same
    /// for all three). Where the segment meets an edge of the triangle exactly, the watertight
    /// test's `hit` decides (it gives such a crossing to one triangle of the edge). +1 from the
    /// eye's side to behind, -1 the other way.
    fn pierce(
        a: DVec3,
        b: DVec3,
        tri: [DVec3; 3],
        eye: Side,
        hit: Option<f64>,
    ) -> Option<(f64, i64)> {
        let [p, q, r] = tri;
        let side = |x: DVec3| match Side::of(orient3d(p, q, r, x)) {
            Side::On => eye,
            s => s,
        };
        let (sa, sb) = (side(a), side(b));
        if sa == sb {
            return None;
        }
        let e = [
            Side::of(orient3d(a, b, p, q)),
            Side::of(orient3d(a, b, q, r)),
            Side::of(orient3d(a, b, r, p)),
        ];
        let inside = if e.contains(&Side::On) {
            hit.is_some()
        } else {
            e[0] == e[1] && e[1] == e[2]
        };
        if !inside {
            return None;
        }
        let t = hit.unwrap_or_else(|| {
            let (da, db) = (orient3d(p, q, r, a), orient3d(p, q, r, b));
            if da == db { 0.5 } else { da / (da - db) }
        });
        Some((t.clamp(0.0, 1.0), if sa == eye { 1 } else { -1 }))
    }

    /// The hidden intervals of `line` for QI `q0` at its start and `events` along it, and
    /// its QI at the end.
    fn walk(q0: i64, events: &[(f64, i64)], c: &mut Counts) -> (Vec<(f64, f64)>, i64) {
        let mut hidden = Vec::new();
        let mut q = q0;
        let mut from = 0.0;
        for &(t, d) in events {
            if q > 0 {
                hidden.push((from, t));
            }
            q += d;
            from = t;
        }
        if q > 0 {
            hidden.push((from, 1.0));
        }
        if q0 < 0 || q < 0 {
            c.negative += 1;
        }
        (hidden, q)
    }
}

impl HiddenLine for Appel {
    fn name(&self) -> &'static str {
        "appel"
    }

    fn domain(&self) -> Domain {
        Domain(&[Requirement::BeyondNearPlane])
    }

    fn render(&self, view: &View<'_>) -> RenderedLines {
        // The view's BVH is built here, outside the parallel loops below that cast the
        // starting rays: its build runs rayon jobs, and a first use from inside one could
        // wait on itself ([`View::bvh`]).
        let _ = view.bvh();
        let prep = Prep::new(view);
        let mut lines = edge_lines(view, &self.edges);
        // Silhouettes along the diagonals of faces that are not planar: contours of the
        // surface as drawn, though not edges of the mesh (the mesh's edges are sorted by
        // their vertex pairs).
        let mesh_edges = view.scene().edges().edges();
        let mut folds = 0u64;
        for ct in &prep.contours {
            let [i, j] = ct.ends;
            let key = [i.min(j), i.max(j)];
            if mesh_edges
                .binary_search_by(|e| e.vertices.cmp(&key))
                .is_err()
            {
                folds += 1;
                lines.push(Line {
                    a: prep.vp[i as usize],
                    b: prep.vp[j as usize],
                    ends: [i, j],
                    edge: u32::MAX,
                    faces: ct.faces,
                    kind: LineKind::Edge,
                });
            }
        }
        let mut c = Counts::default();
        // Events along every line, in parallel.
        let per: Vec<(Vec<(f64, i64)>, Counts)> = lines
            .par_iter()
            .map_init(Vec::new, |seen, l| {
                let mut k = Counts::default();
                let e = prep.events(l, &mut k, seen);
                (e, k)
            })
            .collect();
        // The drawn-edge graph: lines at each vertex (CSR, in line order).
        let nv = prep.vp.len();
        let mut at_start = vec![0u32; nv + 1];
        for l in &lines {
            at_start[l.ends[0] as usize + 1] += 1;
            at_start[l.ends[1] as usize + 1] += 1;
        }
        for v in 0..nv {
            at_start[v + 1] += at_start[v];
        }
        let mut at_fill = at_start.clone();
        let mut at_list = vec![0u32; at_start[nv] as usize];
        for (i, l) in lines.iter().enumerate() {
            for &v in &l.ends {
                at_list[at_fill[v as usize] as usize] = i as u32;
                at_fill[v as usize] += 1;
            }
        }
        let at =
            |v: u32| &at_list[at_start[v as usize] as usize..at_start[v as usize + 1] as usize];
        let mut vertex_qi: Vec<Option<i64>> = vec![None; nv];
        let mut hidden: Vec<Vec<(f64, f64)>> = vec![Vec::new(); lines.len()];
        let mut done = vec![false; lines.len()];
        let incident = |v: u32| {
            let faces: Vec<u32> = prep
                .triangles_at(v)
                .iter()
                .map(|&t| view.scene().triangle_faces()[t as usize])
                .collect();
            move |f: u32| faces.contains(&f)
        };
        for start in 0..lines.len() {
            if done[start] {
                continue;
            }
            // A start where the ray count is the QI of every side of the point: an end of
            // the line whose image lies on no edge image in front of it, or else an inner
            // point of the line.
            c.starts += 1;
            let l0 = &lines[start];
            let mut stack = Vec::new();
            for &v in &l0.ends {
                let tf = view.scene().triangle_faces();
                let faces = incident(v);
                let skip = |t: u32| faces(tf[t as usize]);
                let at_v = |e: &[u32; 2]| e.contains(&v);
                let (n, fragile) = prep.start_count(prep.vp[v as usize], &skip, 0.0, &at_v);
                if !fragile {
                    vertex_qi[v as usize] = Some(n);
                    stack.push(v);
                    break;
                }
            }
            if stack.is_empty() {
                let tris = view.scene().triangles();
                let skip = |t: u32| {
                    let t = tris[t as usize];
                    t.contains(&l0.ends[0]) && t.contains(&l0.ends[1])
                };
                let (ev, _) = &per[start];
                let q0 = prep.inner_start(l0, ev, &skip);
                let (h, q1) = Prep::walk(q0, ev, &mut c);
                hidden[start] = h;
                done[start] = true;
                let [a, b] = l0.ends;
                for (v, qv) in [(a, q0 - prep.cover_at(a, b)), (b, q1 - prep.cover_at(b, a))] {
                    if vertex_qi[v as usize].is_none() {
                        vertex_qi[v as usize] = Some(qv);
                        stack.push(v);
                    }
                }
            }
            while let Some(v) = stack.pop() {
                let qv = vertex_qi[v as usize].expect("set before it is pushed");
                for &li in at(v) {
                    if done[li as usize] {
                        continue;
                    }
                    done[li as usize] = true;
                    let l = &lines[li as usize];
                    let (ev, _) = &per[li as usize];
                    let (v_is_a, w) = if l.ends[0] == v {
                        (true, l.ends[1])
                    } else {
                        (false, l.ends[0])
                    };
                    let total: i64 = ev.iter().map(|e| e.1).sum();
                    let q_here = qv + prep.cover_at(v, w);
                    let q0 = if v_is_a { q_here } else { q_here - total };
                    let (h, q1) = Prep::walk(q0, ev, &mut c);
                    hidden[li as usize] = h;
                    let q_there = if v_is_a { q1 } else { q0 };
                    let qw = q_there - prep.cover_at(w, v);
                    match vertex_qi[w as usize] {
                        None => {
                            vertex_qi[w as usize] = Some(qw);
                            stack.push(w);
                        }
                        Some(x) if x != qw => c.inconsistent += 1,
                        Some(_) => {}
                    }
                }
            }
        }
        let mut out = VisibleLines::new(view.width(), view.height());
        for ((l, h), (_, k)) in lines.iter().zip(&mut hidden).zip(&per) {
            c += *k;
            c.lines += 1;
            pieces_into(view, l, h, &mut out.segments);
        }
        // Intersection lines: each its own start.
        let inter = intersection_lines(view);
        let segs: Vec<(Vec<raster_core::LineSegment>, Counts)> = inter
            .par_iter()
            .map_init(Vec::new, |seen, l| {
                let mut k = Counts {
                    intersection_lines: 1,
                    starts: 1,
                    ..Counts::default()
                };
                // Start from the middle: the ends lie on edges of the two faces, where the
                // faces beside those edges begin or stop covering the line.
                let skip = |f: u32| l.faces.contains(&f);
                let q_mid = prep.layers_before(l.at(0.5), &skip, 1e-9);
                let ev = prep.events(l, &mut k, seen);
                let before: i64 = ev.iter().filter(|e| e.0 < 0.5).map(|e| e.1).sum();
                let q0 = q_mid - before;
                let (mut h, _) = Prep::walk(q0, &ev, &mut k);
                (pieces(view, l, &mut h), k)
            })
            .collect();
        for (s, k) in segs {
            out.segments.extend(s);
            c += k;
        }
        let mut report = Report::default();
        report.add("lines", c.lines);
        report.add("intersection_lines", c.intersection_lines);
        report.add("contour_edges", prep.contours.len() as u64);
        report.add("fold_lines", folds);
        report.add("starts", c.starts);
        report.add("line_contour_pairs", c.pairs);
        report.add("rejected_by_depth_interval", c.rejected_depth);
        report.add("rejected_by_rectangle", c.rejected_rect);
        report.add("crossing_tests", c.crossing_tests);
        report.add("crossings", c.crossings);
        report.add("crossings_in_front", c.crossings_in_front);
        report.add("piercings", c.piercings);
        report.add("qi_inconsistencies", c.inconsistent);
        report.add("negative_qi", c.negative);
        RenderedLines { lines: out, report }
    }
}
