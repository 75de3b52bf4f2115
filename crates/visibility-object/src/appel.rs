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
//! counted as crossing the chain once or not at all, never twice; crossing points and depths
//! are then computed in f64 (their errors move a cut along the line by rounding, or matter
//! only where the two lines meet in space). Where two paths reach a vertex with different QI
//! the counter `qi_inconsistencies` says so (zero on every scene of the suite).
//!
//! Domain: every vertex beyond the near plane (the near plane would cut faces into new
//! contours). Cost: O(n) set-up for n triangles, then per line the contour edges whose image
//! boxes meet its own (a uniform grid), O(log n) ray queries per start and per line for the
//! faces it pierces. Ties and degenerate input: faces seen edge-on cover nothing and fold
//! nothing; zero-length lines in the image are dropped.

use std::collections::HashMap;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use raster_core::predicates::{orient2d, orient3d};
use raster_core::{
    BACKGROUND, Domain, EdgeSelection, HiddenLine, Interval, LineKind, Rect, RenderedLines, Report,
    Requirement, Side, View, VisibleLines,
};

use crate::lines::{Line, edge_lines, intersection_lines, pieces};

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
}

/// A uniform grid of contour boxes over the image.
struct Grid {
    n: i64,
    lo: DVec2,
    cell: DVec2,
    cells: Vec<Vec<u32>>,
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
            cells: vec![Vec::new(); (n * n) as usize],
        };
        for (i, r) in rects.iter().enumerate() {
            let (x0, y0, x1, y1) = g.range(r);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    g.cells[(y * n + x) as usize].push(i as u32);
                }
            }
        }
        g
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

impl std::ops::AddAssign for Counts {
    fn add_assign(&mut self, o: Counts) {
        self.lines += o.lines;
        self.intersection_lines += o.intersection_lines;
        self.starts += o.starts;
        self.pairs += o.pairs;
        self.rejected_depth += o.rejected_depth;
        self.rejected_rect += o.rejected_rect;
        self.crossing_tests += o.crossing_tests;
        self.crossings += o.crossings;
        self.crossings_in_front += o.crossings_in_front;
        self.piercings += o.piercings;
        self.inconsistent += o.inconsistent;
        self.negative += o.negative;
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
        // The third vertex of each triangle across each of its edges, by face.
        let mut across: HashMap<(u32, u32), Vec<(u32, u32)>> = HashMap::new();
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (i, j, o) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                across
                    .entry((i.min(j), i.max(j)))
                    .or_default()
                    .push((tf[t], o));
            }
        }
        let mut prep = Prep {
            view,
            vp,
            perspective,
            contours: Vec::new(),
            grid: Grid::new(&[], view.width(), view.height()),
            vt_start: Vec::new(),
            vt: Vec::new(),
        };
        // Every edge of the triangulation: a face's own diagonals fold too where the face is
        // not planar.
        let mut keys: Vec<&(u32, u32)> = across.keys().collect();
        keys.sort_unstable();
        let contours: Vec<Contour> = keys
            .par_iter()
            .filter_map(|&&(i, j)| {
                let list = &across[&(i, j)];
                let mut jump = 0i64;
                for &(_, third) in list {
                    let s = prep.side(vp[i as usize], vp[j as usize], vp[third as usize]);
                    jump += match s {
                        Side::Back => 1,
                        Side::Front => -1,
                        Side::On => 0,
                    };
                }
                (jump != 0).then(|| {
                    let (a, b) = (vp[i as usize], vp[j as usize]);
                    Contour {
                        ends: [i, j],
                        faces: [
                            list.first().map_or(BACKGROUND, |x| x.0),
                            list.get(1).map_or(BACKGROUND, |x| x.0),
                        ],
                        jump,
                        depth: Interval::of([-a.z, -b.z]),
                        rect: Rect::of([view.project(a), view.project(b)]),
                    }
                })
            })
            .collect();
        let rects: Vec<Rect> = contours.iter().map(|c| c.rect).collect();
        prep.grid = Grid::new(&rects, view.width(), view.height());
        prep.contours = contours;
        let nv = vp.len();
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
            let s_q = self.side(pv, p, q);
            if s_q == Side::On
                || self.side(pv, p, pw) != s_q
                || self.side(pv, q, pw) != self.side(pv, q, p)
            {
                continue;
            }
            let anchor = [pv, p, q];
            let eye = self.view.anchor_facing(anchor);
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
    fn events(&self, line: &Line, c: &mut Counts) -> Vec<(f64, i64)> {
        let (a, b) = (line.a, line.b);
        // An intersection line ends on edges of its own two faces.
        let edges_of_own = |ct: &Contour| {
            line.kind == LineKind::Intersection && ct.faces.iter().any(|f| line.faces.contains(f))
        };
        let mut ev = Vec::new();
        let rect = Rect::of([self.view.project(a), self.view.project(b)]);
        let depth = Interval::of([-a.z, -b.z]);
        let (x0, y0, x1, y1) = self.grid.range(&rect);
        let mut seen: Vec<u32> = Vec::new();
        for y in y0..=y1 {
            for x in x0..=x1 {
                seen.extend_from_slice(&self.grid.cells[(y * self.grid.n + x) as usize]);
            }
        }
        seen.sort_unstable();
        seen.dedup();
        for ci in seen {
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
            let p = line.at(t);
            let q = c0 + (c1 - c0) * u;
            if -q.z < -p.z {
                c.crossings_in_front += 1;
                // From a's side to b's: left (Front, +1) to right is +jump.
                ev.push((t, if sa > 0 { ct.jump } else { -ct.jump }));
            }
        }
        // Faces the line passes through: not its own two (an intersection line lies in
        // them), not triangles at its end vertices (a segment from a triangle's corner meets
        // its plane only there).
        let tris = self.view.scene().triangles();
        let skip = |h: &raster_core::Hit| -> bool {
            if line.kind == LineKind::Intersection {
                return line.faces.contains(&h.face);
            }
            let t = tris[h.triangle as usize];
            t.contains(&line.ends[0]) || t.contains(&line.ends[1])
        };
        let margin = 1e-9;
        self.view
            .bvh()
            .all_hits(a, b - a, margin, 1.0 - margin, |h| {
                if skip(&h) {
                    return;
                }
                let tri = tris[h.triangle as usize].map(|i| self.vp[i as usize]);
                let eye = self.view.anchor_facing(tri);
                let sa = Side::of(orient3d(tri[0], tri[1], tri[2], a));
                if eye == Side::On || sa == Side::On {
                    return;
                }
                c.piercings += 1;
                ev.push((h.t, if sa == eye { 1 } else { -1 }));
            });
        ev.sort_by(|x, y| x.0.total_cmp(&y.0));
        ev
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
        let prep = Prep::new(view);
        let mut lines = edge_lines(view, &self.edges);
        // Silhouettes along the diagonals of faces that are not planar: contours of the
        // surface as drawn, though not edges of the mesh.
        let mesh_edges: std::collections::HashSet<(u32, u32)> = view
            .scene()
            .edges()
            .edges()
            .iter()
            .map(|e| {
                (
                    e.vertices[0].min(e.vertices[1]),
                    e.vertices[0].max(e.vertices[1]),
                )
            })
            .collect();
        let mut folds = 0u64;
        for ct in &prep.contours {
            let [i, j] = ct.ends;
            if !mesh_edges.contains(&(i.min(j), i.max(j))) {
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
            .map(|l| {
                let mut k = Counts::default();
                let e = prep.events(l, &mut k);
                (e, k)
            })
            .collect();
        // The drawn-edge graph: lines at each vertex.
        let nv = prep.vp.len();
        let mut at: Vec<Vec<u32>> = vec![Vec::new(); nv];
        for (i, l) in lines.iter().enumerate() {
            at[l.ends[0] as usize].push(i as u32);
            at[l.ends[1] as usize].push(i as u32);
        }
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
            let v0 = lines[start].ends[0];
            if vertex_qi[v0 as usize].is_none() {
                c.starts += 1;
                let skip = incident(v0);
                vertex_qi[v0 as usize] = Some(prep.layers_before(prep.vp[v0 as usize], &skip, 0.0));
            }
            let mut stack = vec![v0];
            while let Some(v) = stack.pop() {
                let qv = vertex_qi[v as usize].expect("set before it is pushed");
                for &li in &at[v as usize] {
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
            out.segments.extend(pieces(view, l, h));
        }
        // Intersection lines: each its own start.
        let inter = intersection_lines(view);
        let segs: Vec<(Vec<raster_core::LineSegment>, Counts)> = inter
            .par_iter()
            .map(|l| {
                let mut k = Counts {
                    intersection_lines: 1,
                    starts: 1,
                    ..Counts::default()
                };
                // Start from the middle: the ends lie on edges of the two faces, where the
                // faces beside those edges begin or stop covering the line.
                let skip = |f: u32| l.faces.contains(&f);
                let q_mid = prep.layers_before(l.at(0.5), &skip, 1e-9);
                let ev = prep.events(l, &mut k);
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
